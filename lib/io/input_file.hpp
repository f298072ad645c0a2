// The one place inputs are opened and read: stdin for "-", otherwise a file that is not a directory.
#pragma once
#include <cstddef>
#include <string>

namespace wh::io {

// The name messages use for an input path: "<stdin>" for "-", else the path.
std::string display_name(const std::string& path);

// A whole file's bytes: the one reader of whole files. `what` names it in errors ("the levels table"): "PATH: is a
// directory, expected WHAT", "PATH: cannot open WHAT: <the system's reason>", "PATH: cannot read WHAT".
std::string read_whole_file(const std::string& path, const std::string& what);

// An input path opened for reading. Errors name display_name(path); `expected` ends the directory message
// ("a stream file": "runs: is a directory, expected a stream file").
class InputFile {
 public:
  InputFile(const std::string& path, const std::string& expected);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  // read(2) of up to size bytes, retrying on EINTR: what the input has now (a pipe gives what is written), 0 at
  // the end. Other errors throw Error.
  size_t read(char* data, size_t size);
  // Waits up to timeout_ms for the input to have bytes to read or to end; false when it has neither by then.
  bool wait(int timeout_ms);
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  int fd_ = -1;
  bool owns_fd_ = false;
};

}  // namespace wh::io
