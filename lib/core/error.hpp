// Error kinds shared by the library and the programs: they decide the exit status (1 runtime, 2 usage).
#pragma once
#include <stdexcept>
#include <string>

namespace wh {

// A runtime failure (bad input file, solver blow-up, I/O error): exit status 1.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A usage failure (bad flag value, malformed spec): exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The reader of our output went away (closed pipe): stop quietly, as a Unix filter does.
struct BrokenPipe : std::runtime_error {
  BrokenPipe() : std::runtime_error("broken pipe") {}
};

// A stop signal (core/stop_signal) ended an open or a write that waited on a reader (a FIFO): the run ends as
// stopped by that signal (exit 128 + signal), the message saying what was left unwritten.
struct Stopped : std::runtime_error {
  Stopped(int sig, const std::string& what) : std::runtime_error(what), signal(sig) {}
  int signal;
};

}  // namespace wh
