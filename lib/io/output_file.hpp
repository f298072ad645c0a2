// The one place outputs are opened and written: whole or not at all onto regular files, straight through to
// devices and pipes, never over anything else.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>

namespace wh::io {

// An output path opened for writing. "-" is stdout. A regular file (existing or new) is written to a temporary
// file beside it and renamed over it on commit, keeping the old file's mode; a character device or FIFO (/dev/null,
// >(cmd)) and the open descriptors /dev/stdout, /dev/stderr and /dev/fd/N are written straight through; a
// symbolic link is followed to the file it names. Directories, block devices, sockets and read-only files are
// refused. A temporary file never outlives the process: the destructor, exit() and fatal signals remove it.
// Once a stop signal has been caught (core/stop_signal), a FIFO's open that waits for a reader throws Stopped.
class OutputFile {
 public:
  explicit OutputFile(const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // All of it, or Error; a regular file is then cut back to where this write began, so a full disk leaves a log
  // written in place ending at its last whole write (one record each).
  void write(const char* data, size_t size);
  void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }
  // Finish: a temporary file is synced, closed and renamed into place; without commit it is removed.
  void commit();
  // Put a temporary file in place now (synced, renamed) and go on writing to it there, for logs that replace
  // the old one only once the run has come far enough; commit then only syncs and closes.
  void publish();
  // The path as given, or "<stdout>": the name messages use.
  const std::string& name() const { return name_; }
  // Whether the output goes through a temporary file (false: straight through, e.g. a pipe).
  bool replaces() const { return !temp_path_.empty(); }

 private:
  std::string name_;
  std::string target_;     // the regular file the temporary one replaces (symbolic links followed)
  std::string temp_path_;  // empty when writing straight through
  int fd_ = -1;
  bool owns_fd_ = false;
  bool committed_ = false;
  bool published_ = false;  // the temporary file was renamed into place and is written there
};

// write(2) until every byte is out, retrying on EINTR; a closed pipe throws BrokenPipe, other errors Error naming name.
// After a stop signal, a reader that takes nothing for a second throws Stopped.
void write_all(int fd, const char* data, size_t size, const std::string& name);
// Write bytes to path (or stdout for "-") through an OutputFile.
void write_file(const std::string& path, std::string_view bytes);

}  // namespace wh::io
