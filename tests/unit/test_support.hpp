// What many unit tests need: a scratch directory, a file's bytes, and the shipped robot (loaded once).
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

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

}  // namespace wh::test
