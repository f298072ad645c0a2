// The action stream reader (wheely-sim replay and pipe): an input cut anywhere inside a record is an error that
// names the byte where the record began, never a shorter run; the end record ends the input, and an input of a
// version that has one is cut without it.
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

namespace {
// The file of these bytes, in the temporary directory.
std::string file_of(const std::string& bytes, const std::string& name) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("wheely_actions_" + std::to_string(::getpid()) + name)).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string error_reading(const std::string& path) {
  try {
    records_in(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ActionInput, TheEndRecordEndsTheInputAndAVersionThatHasOneIsCutWithoutIt) {
  // 1.1 (a controller's header keys) came before the end record, 1.2 with it.
  for (const char* version : {"1.0", "1.1", "1.2"}) {
    SCOPED_TRACE(version);
    std::string bytes = io::Map().put("format", "wheely.actions").put("version", version).bytes();
    std::vector<size_t> boundaries{bytes.size()};
    for (int i = 0; i < 3; ++i) {
      bytes += io::Map().put("action", std::vector<double>{0.25 * i, -0.5 * i}).bytes();
      boundaries.push_back(bytes.size());
    }
    const std::string end = io::Map().put("end_of_stream", true).put("records", 3).bytes();
    EXPECT_EQ(records_in(file_of(bytes + end, ".mp")), 3u);
    const bool needs_end = std::string(version) == "1.2";
    for (size_t k = 0; k < boundaries.size(); ++k) {
      const std::string path = file_of(bytes.substr(0, boundaries[k]), ".mp");
      if (!needs_end) {
        EXPECT_EQ(records_in(path), k);
        continue;
      }
      EXPECT_EQ(error_reading(path), path + ": byte " + std::to_string(boundaries[k]) + ": the stream was cut: it ends after " +
                                         std::to_string(k) + " records without its end record (every wheely.actions 1.2 "
                                         "stream ends with one: the program writing it did not finish)");
    }
    std::string path = file_of(bytes + io::Map().put("end_of_stream", true).put("records", 2).bytes(), ".mp");
    EXPECT_EQ(error_reading(path).rfind(path + ": byte " + std::to_string(bytes.size()) + ": record 4: field 'records': "
                                        "expected the count of the records before the end record, 3", 0), 0u)
        << error_reading(path);
    path = file_of(bytes + end + io::Map().put("action", std::vector<double>{0, 0}).bytes(), ".mp");
    EXPECT_EQ(error_reading(path), path + ": byte " + std::to_string(bytes.size() + end.size()) +
                                       ": data after the end record: expected the stream to end there");
  }
  // JSON Lines, as a driver writes them: the end record, blank lines after it allowed, anything else not.
  const std::string json = "{\"format\": \"wheely.actions\", \"version\": \"1.2\"}\n{\"action\": [1, 2]}\n{\"action\": [3, 4]}\n";
  const std::string end = "{\"end_of_stream\": true, \"records\": 2}\n";
  EXPECT_EQ(records_in(file_of(json + end + "\n", ".jsonl")), 2u);
  std::string path = file_of(json, ".jsonl");
  EXPECT_EQ(error_reading(path).rfind(path + ": line 4: the stream was cut: it ends after 2 records", 0), 0u)
      << error_reading(path);
  path = file_of(json + end + "{\"action\": [0, 0]}\n", ".jsonl");
  EXPECT_EQ(error_reading(path), path + ": line 5: data after the end record: expected the stream to end there");
}
