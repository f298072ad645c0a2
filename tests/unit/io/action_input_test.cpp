// The action stream reader (wheely-sim replay and pipe): an input cut anywhere inside a record is an error that
// names the byte where the record began, never a shorter run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "core/error.hpp"
#include "io/record.hpp"
#include "io/action_input.hpp"

using namespace wh;

namespace {

// Reads every record of the file; returns how many, or throws what the reader throws.
size_t records_in(const std::string& path) {
  io::ActionInput in(path);
  size_t n = 0;
  while (const io::Fields* r = in.next()) {
    double a[2];
    in.action(*r, 2, a);
    ++n;
  }
  return n;
}

}  // namespace

TEST(ActionInput, StreamCutInsideARecordIsAnErrorAtItsOffset) {
  std::string bytes = io::Map().put("format", "wheely.actions").put("version", "1.0").bytes();
  std::vector<size_t> boundaries{bytes.size()};
  for (int i = 0; i < 3; ++i) {
    bytes += io::Map().put("action", std::vector<double>{0.25 * i, -0.5 * i}).put("t", 0.02 * i).bytes();
    boundaries.push_back(bytes.size());
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / ("wheely_actions_" + std::to_string(::getpid()) + ".mp")).string();
  size_t record = 0;
  for (size_t cut = boundaries[0]; cut <= bytes.size(); ++cut) {
    std::ofstream(path, std::ios::binary) << bytes.substr(0, cut);
    while (record + 1 < boundaries.size() && boundaries[record + 1] <= cut) ++record;
    if (cut == boundaries[record]) {
      EXPECT_EQ(records_in(path), record) << "cut at " << cut;
      continue;
    }
    try {
      size_t n = records_in(path);
      ADD_FAILURE() << "cut at byte " << cut << " read as " << n << " whole records";
    } catch (const Error& e) {
      const std::string want = path + ": byte " + std::to_string(boundaries[record]) + ": record " +
                               std::to_string(record + 1) + ": truncated";
      EXPECT_EQ(std::string(e.what()).rfind(want, 0), 0u) << e.what() << "\nexpected: " << want;
    }
  }
  std::filesystem::remove(path);
}
