// --export's file handling (lib/export/export): the format by extension, anything else refused by the setting's
// name, and a file that cannot be written an error naming it (nothing left behind).
#include <gtest/gtest.h>

#include <filesystem>

#include "export/export.hpp"
#include "io/bad_value.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::exporter;

namespace {
Model tiny() {
  Model m;
  m.source = "tiny.policy";
  m.obs_size = 2;
  m.rows = {0};
  m.net.spec = {2, {}, 1, nn::Activation::elu};
  m.net.params = {0.5f, -1.f, 0.25f};
  m.action_clip = 1;
  m.target_scale = {1.f};
  m.target_offset = {0.f};
  m.joint_names = {"A"};
  return m;
}
}  // namespace

TEST(ExportFile, TheExtensionNamesTheFormat) {
  EXPECT_EQ(format_of("flat.onnx"), Format::onnx);
  EXPECT_EQ(format_of("dir/flat.c"), Format::c);
  for (const char* bad : {"flat.txt", "flat", "flat.ONNX", ".onnx", "-", "dir/.c", "flat.onnx/"}) {
    const std::string e = test::error_of<BadValue>([&] { format_of(bad); });
    EXPECT_NE(e.find(std::string("export '") + bad + "': expected FILE.onnx (an ONNX model) or FILE.c"), std::string::npos)
        << bad << ": " << e;
  }
}

TEST(ExportFile, WritesEitherFormatAndNamesAPathItCannotWrite) {
  const std::string dir = test::temp_dir("export_file");
  write_model(tiny(), dir + "/tiny.onnx", "rollout 0.1.0");
  write_model(tiny(), dir + "/tiny-one.c", "rollout 0.1.0");
  EXPECT_EQ(test::read_file(dir + "/tiny.onnx")[0], 0x08);
  EXPECT_NE(test::read_file(dir + "/tiny-one.c").find("void tiny_one_step("), std::string::npos);
  const std::string missing = dir + "/no/such/dir/tiny.onnx";
  EXPECT_NE(test::error_of([&] { write_model(tiny(), missing, "rollout 0.1.0"); }).find(missing), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir + "/no"));
  std::filesystem::remove_all(dir);
}
