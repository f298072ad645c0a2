// What many unit tests need: a scratch directory, a file's bytes, the shipped robot (loaded once), the message an
// error gives and a record's bytes unpacked.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include <msgpack.hpp>

#include "core/error.hpp"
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

}  // namespace wh::test
