// What many unit tests need: a scratch directory, a file's bytes, a shipped policy's path, a big-endian field, the
// shipped robot (loaded once), the message an error gives, a record's bytes unpacked and a child process stopped by
// a signal.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include <msgpack.hpp>

#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "io/record.hpp"
#include "robot/model.hpp"

namespace wh::test {

// A directory of this test process under the system's temporary one, created if missing: wheely_<name>_<pid>.
inline std::string temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("wheely_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

// The whole file as bytes ("" if it cannot be read: the assertions that follow say what was expected).
inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The path of a file shipped under share/policies/ in the source tree.
inline std::string shipped(const std::string& file) { return std::string(WHEELY_SOURCE_DIR) + "/share/policies/" + file; }

// The big-endian 32-bit number at byte `at` of s (PNG chunk lengths and fields).
inline uint32_t be32(const std::string& s, size_t at) {
  return static_cast<uint32_t>(static_cast<unsigned char>(s[at])) << 24 |
         static_cast<uint32_t>(static_cast<unsigned char>(s[at + 1])) << 16 |
         static_cast<uint32_t>(static_cast<unsigned char>(s[at + 2])) << 8 | static_cast<unsigned char>(s[at + 3]);
}

// The robot in the source tree (robots/wheely.urdf), shared by every test.
inline std::shared_ptr<const robot::Model> wheely() {
  static auto m = std::make_shared<const robot::Model>(robot::load_urdf(std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf"));
  return m;
}

// The message of the E (wh::Error unless named) that fn throws, or "" when it throws none.
template <typename E = Error, typename Fn>
std::string error_of(Fn fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

// A record's packed bytes read back as a msgpack object (the handle keeps it alive).
inline msgpack::object_handle unpack(const io::Map& m) {
  const std::string bytes = m.bytes();
  return msgpack::unpack(bytes.data(), bytes.size());
}

// Runs body in a child process that catches stop signals (core/stop_signal) and signals `sig` to it every 50 ms,
// once it has begun body, until it exits (the first may come before body blocks): body's return value, which is
// the child's exit status, or -1 when it died of a signal or did not end within 5 s.
inline int exit_status_under_signal(const std::function<int()>& body, int sig) {
  int ready[2];
  if (::pipe(ready) != 0) return -1;
  const pid_t child = ::fork();
  if (child < 0) return -1;
  if (child == 0) {
    catch_stop_signals();
    if (::write(ready[1], "r", 1) != 1) ::_exit(126);
    ::_exit(body());
  }
  ::close(ready[1]);
  char c;
  const bool began = ::read(ready[0], &c, 1) == 1;
  ::close(ready[0]);
  for (int tries = 0; began && tries < 100; ++tries) {
    int status = 0;
    if (::waitpid(child, &status, WNOHANG) == child) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    ::kill(child, sig);
    ::usleep(50 * 1000);
  }
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  return -1;
}

}  // namespace wh::test
