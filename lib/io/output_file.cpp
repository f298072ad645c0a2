// Opening and writing outputs: atomic onto regular files, straight through to devices and pipes.
#include "io/output_file.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <vector>

#include "core/error.hpp"
#include "core/stop_signal.hpp"

namespace wh::io {

namespace {

std::string errno_text() { return std::strerror(errno); }

// ---------------------------------------------------------------- temporary files that die with the process

// Live temporary paths, in fixed storage a signal handler can read without allocating or locking.
constexpr size_t kTempSlots = 64;
constexpr size_t kTempPathMax = 4096;
char g_temp_paths[kTempSlots][kTempPathMax];
std::atomic<bool> g_temp_live[kTempSlots];
std::mutex g_temp_mutex;

// Remove every live temporary file; async-signal-safe (unlink and atomics only).
void remove_live_temps() {
  for (size_t i = 0; i < kTempSlots; ++i)
    if (g_temp_live[i].load()) ::unlink(g_temp_paths[i]);
}

// Signals that end the process by default: remove the temporary files, then die of the signal as before.
constexpr int kFatalSignals[] = {SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGPIPE, SIGALRM, SIGUSR1, SIGUSR2,
                                 SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGXCPU, SIGXFSZ};

extern "C" void remove_temps_and_die(int sig) {
  remove_live_temps();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

extern "C" void remove_temps_at_exit() { remove_live_temps(); }

// Once per process: handlers on the fatal signals whose action is still the default (a program's own handler,
// or an ignored SIGHUP under nohup, stays), and exit() cleanup (libgomp exits when it cannot start a thread).
void install_cleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kFatalSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL || (old.sa_flags & SA_SIGINFO)) continue;
      struct sigaction sa {};
      sa.sa_handler = remove_temps_and_die;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESETHAND;
      ::sigaction(sig, &sa, nullptr);
    }
    std::atexit(remove_temps_at_exit);
  });
}

// Record a temporary path for removal at exit or on a fatal signal; returns its slot (or -1 when full or too long,
// in which case only the destructor removes it).
int register_temp(const std::string& path) {
  install_cleanup();
  if (path.size() >= kTempPathMax) return -1;
  std::lock_guard<std::mutex> lock(g_temp_mutex);
  for (size_t i = 0; i < kTempSlots; ++i) {
    if (g_temp_live[i].load()) continue;
    std::memcpy(g_temp_paths[i], path.c_str(), path.size() + 1);
    g_temp_live[i].store(true);
    return static_cast<int>(i);
  }
  return -1;
}

void forget_temp(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_temp_mutex);
  for (size_t i = 0; i < kTempSlots; ++i)
    if (g_temp_live[i].load() && path == g_temp_paths[i]) g_temp_live[i].store(false);
}

// ---------------------------------------------------------------- what the path is

// Paths that name a descriptor this process already has open: written straight through, whatever they lead to.
bool names_open_descriptor(const std::string& path) {
  return path == "/dev/stdout" || path == "/dev/stderr" || path.rfind("/dev/fd/", 0) == 0 ||
         path.rfind("/proc/self/fd/", 0) == 0;
}

// Follow symbolic links to the path they finally name (which may not exist yet: a link to a new file).
std::string follow_links(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path p = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p.string();
    std::error_code ec;
    fs::path target = fs::read_symlink(p, ec);
    if (ec) throw Error(path + ": cannot read the symbolic link: " + ec.message());
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  throw Error(path + ": too many levels of symbolic links");
}

mode_t new_file_mode() {
  // umask can only be read by setting it: once, before any thread writes files.
  static const mode_t mask = [] {
    mode_t m = ::umask(022);
    ::umask(m);
    return m;
  }();
  return 0666 & ~mask;
}

// After a stop signal, how long a write waits for its reader to take more (a pipe's reader that is alive gets the
// rest of the record; one that reads nothing ends the run).
constexpr int kStopGraceMs = 1000;

// Whether fd takes more bytes within kStopGraceMs (other signals do not cut the wait short).
bool takes_more_soon(int fd) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kStopGraceMs);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    struct pollfd p {fd, POLLOUT, 0};
    const int n = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
    if (n == 0) return false;
    if (n > 0 || errno != EINTR) return true;  // room, or an error the write reports
  }
}

}  // namespace

void write_all(int fd, const char* data, size_t size, const std::string& name) {
  while (size > 0) {
    size_t chunk = size;
    if (const int sig = stop_signal()) {
      // Write only what the reader has room for (a pipe takes PIPE_BUF bytes once poll says it may), so that a
      // reader that reads nothing cannot hold the write for ever.
      if (!takes_more_soon(fd))
        throw Stopped(sig, name + ": not written whole (its reader took nothing for a second)");
      chunk = std::min<size_t>(size, PIPE_BUF);
    }
    ssize_t n = ::write(fd, data, chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EPIPE) throw BrokenPipe();
      throw Error(name + ": write failed: " + errno_text());
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
}

OutputFile::OutputFile(const std::string& path) : name_(path) {
  if (path == "-" || path.empty()) {
    name_ = "<stdout>";
    fd_ = STDOUT_FILENO;
    return;
  }
  struct stat st;
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (!exists && errno != ENOENT) throw Error(path + ": cannot write: " + errno_text());
  if (names_open_descriptor(path) || (exists && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)))) {
    // Truncating is right for a regular file behind /dev/stdout and meaningless elsewhere.
    const int flags = O_WRONLY | O_CLOEXEC | (exists && S_ISREG(st.st_mode) ? O_TRUNC : 0);
    const std::string no_reader = path + ": not written (no reader opened it)";
    if (exists && S_ISFIFO(st.st_mode) && stop_signal() != 0) {
      // Stopping already: a reader that is there takes the output, none will come.
      fd_ = ::open(path.c_str(), flags | O_NONBLOCK);
      if (fd_ < 0 && errno == ENXIO) throw Stopped(stop_signal(), no_reader);
      if (fd_ >= 0) ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
    } else {
      // A FIFO's open waits for its reader; a stop signal ends the wait (any other signal: it goes on waiting).
      do fd_ = ::open(path.c_str(), flags);
      while (fd_ < 0 && errno == EINTR && stop_signal() == 0);
      if (fd_ < 0 && errno == EINTR) throw Stopped(stop_signal(), no_reader);
    }
    if (fd_ < 0) throw Error(path + ": cannot open for writing: " + errno_text());
    owns_fd_ = true;
    return;
  }
  if (exists && S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, expected an output file");
  if (exists && !S_ISREG(st.st_mode))
    throw Error(path + ": is neither a regular file, a character device nor a FIFO: not written over");
  if (exists && ((st.st_mode & 0222) == 0 || ::access(path.c_str(), W_OK) != 0))
    throw Error(path + ": is read-only: not replaced");

  target_ = follow_links(path);
  std::string tmpl_s = target_ + ".tmp.XXXXXX";
  std::vector<char> tmpl(tmpl_s.begin(), tmpl_s.end());
  tmpl.push_back('\0');
  fd_ = ::mkstemp(tmpl.data());
  if (fd_ < 0) throw Error(path + ": cannot create output: " + errno_text());
  owns_fd_ = true;
  temp_path_.assign(tmpl.data());
  register_temp(temp_path_);
  if (exists) {
    // The replacement keeps what the old file was: its mode and, where we may, its owner.
    if (::fchown(fd_, st.st_uid, st.st_gid) != 0) { /* not ours to give away: keep ours */ }
    ::fchmod(fd_, st.st_mode & 07777);
  } else {
    ::fchmod(fd_, new_file_mode());
  }
}

OutputFile::~OutputFile() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_path_.empty()) {
    ::unlink(temp_path_.c_str());
    forget_temp(temp_path_);
  }
}

void OutputFile::write(const char* data, size_t size) {
  if (committed_) throw Error(name_ + ": write after commit");
  struct stat st;
  const off_t before = ::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode) ? ::lseek(fd_, 0, SEEK_CUR) : -1;
  try {
    write_all(fd_, data, size, name_);
  } catch (...) {
    // Half a record at the end would make the whole log unreadable: take back what this write put there.
    if (before >= 0 && ::ftruncate(fd_, before) == 0) ::lseek(fd_, before, SEEK_SET);
    throw;
  }
}

void OutputFile::publish() {
  if (committed_ || temp_path_.empty()) return;
  if (::fsync(fd_) != 0) throw Error(name_ + ": fsync failed: " + errno_text());
  if (::rename(temp_path_.c_str(), target_.c_str()) != 0)
    throw Error(name_ + ": cannot rename into place: " + errno_text());
  forget_temp(temp_path_);
  temp_path_.clear();
  published_ = true;
}

void OutputFile::commit() {
  if (committed_) return;
  if (published_ && ::fsync(fd_) != 0) throw Error(name_ + ": fsync failed: " + errno_text());
  if (!temp_path_.empty()) {
    if (::fsync(fd_) != 0) throw Error(name_ + ": fsync failed: " + errno_text());
    int rc = ::close(fd_);
    fd_ = -1;
    if (rc != 0) throw Error(name_ + ": close failed: " + errno_text());
    if (::rename(temp_path_.c_str(), target_.c_str()) != 0)
      throw Error(name_ + ": cannot rename into place: " + errno_text());
    forget_temp(temp_path_);
  } else if (owns_fd_) {
    int rc = ::close(fd_);
    fd_ = -1;
    if (rc != 0) throw Error(name_ + ": close failed: " + errno_text());
  }
  committed_ = true;
}

void write_file(const std::string& path, std::string_view bytes) {
  OutputFile f(path);
  f.write(bytes);
  f.commit();
}

}  // namespace wh::io
