// Opening and reading inputs: stdin for "-", otherwise a file that is not a directory; and whole-file reads.
#include "io/input_file.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace wh::io {

std::string display_name(const std::string& path) { return path == "-" ? "<stdin>" : path; }

InputFile::InputFile(const std::string& path, const std::string& expected) : name_(display_name(path)) {
  if (path == "-") {
    fd_ = STDIN_FILENO;
    return;
  }
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw Error(name_ + ": cannot open: " + std::strerror(errno));
  owns_fd_ = true;
  struct stat st;
  if (::fstat(fd_, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw Error(name_ + ": is a directory, expected " + expected);
  }
}

InputFile::~InputFile() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
}

size_t InputFile::read(char* data, size_t size) {
  for (;;) {
    const ssize_t r = ::read(fd_, data, size);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw Error(name_ + ": read failed: " + std::strerror(errno));
    return static_cast<size_t>(r);
  }
}

bool InputFile::wait(int timeout_ms) {
  struct pollfd p {};
  p.fd = fd_;
  p.events = POLLIN;
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw Error(name_ + ": poll failed: " + std::strerror(errno));
    return r > 0;
  }
}

std::string read_whole_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": is a directory, expected " + what);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path + ": cannot open " + what + ": " + std::strerror(errno));
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw Error(path + ": cannot read " + what);
  return ss.str();
}

}  // namespace wh::io
