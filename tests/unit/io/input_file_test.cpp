// Opening inputs (lib/io/input_file): "-" is stdin by the name "<stdin>", a file reads its bytes to the end, and a
// missing file or a directory is an Error naming the path; read_whole_file, the one whole-file reader, likewise.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "io/input_file.hpp"
#include "io/output_file.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::io;

TEST(IoInputFile, DisplayNameOfStdinAndFiles) {
  EXPECT_EQ(display_name("-"), "<stdin>");
  EXPECT_EQ(display_name("a/b.mp"), "a/b.mp");
  InputFile in("-", "a stream file");
  EXPECT_EQ(in.name(), "<stdin>");
}

TEST(IoInputFile, ReadsAFileToItsEnd) {
  const std::string dir = test::temp_dir("input_file");
  const std::string path = dir + "/in.bin";
  std::string bytes(10000, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 7);
  write_file(path, bytes);
  InputFile in(path, "a stream file");
  EXPECT_EQ(in.name(), path);
  std::string got;
  char buf[4096];
  while (const size_t n = in.read(buf, sizeof buf)) got.append(buf, n);
  EXPECT_EQ(got, bytes);
  EXPECT_EQ(in.read(buf, sizeof buf), 0u);  // still at the end
  std::filesystem::remove_all(dir);
}

TEST(IoInputFile, MissingFilesAndDirectoriesNameThePath) {
  const std::string dir = test::temp_dir("input_file_dir");
  try {
    InputFile in(dir, "a stream file");
    ADD_FAILURE() << "a directory opened as an input";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": is a directory, expected a stream file");
  }
  try {
    InputFile in(dir + "/missing.mp", "a stream file");
    ADD_FAILURE() << "a missing file opened";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir + "/missing.mp: cannot open: No such file or directory");
  }
  std::filesystem::remove_all(dir);
}

TEST(IoInputFile, ReadWholeFileGivesEveryByteAndNamesWhatItExpected) {
  const std::string dir = test::temp_dir("input_file_whole");
  const std::string path = dir + "/in.bin";
  std::string bytes(70000, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 13 + 1);
  write_file(path, bytes);
  EXPECT_EQ(read_whole_file(path, "a test file"), bytes);
  write_file(path, "");
  EXPECT_EQ(read_whole_file(path, "a test file"), "");
  const auto message = [](const std::string& p) {
    try {
      read_whole_file(p, "a levels table (CSV)");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(dir), dir + ": is a directory, expected a levels table (CSV)");
  EXPECT_EQ(message(dir + "/missing.csv"),
            dir + "/missing.csv: cannot open a levels table (CSV): No such file or directory");
  std::filesystem::remove_all(dir);
}
