// The C writer (lib/export/c_writer): identifiers from file names, float literals that read back as the same
// float, and the functions a policy's and a selector's files declare.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "core/rng.hpp"
#include "export/c_writer.hpp"

using namespace wh;
using namespace wh::exporter;

TEST(ExportCWriter, IdentifiersFromFileStems) {
  EXPECT_EQ(c_identifier("flat"), "flat");
  EXPECT_EQ(c_identifier("stairs-up"), "stairs_up");
  EXPECT_EQ(c_identifier("my policy.v2"), "my_policy_v2");
  EXPECT_EQ(c_identifier("7kinds"), "model_7kinds");
}

TEST(ExportCWriter, FloatLiteralsReadBackExactly) {
  EXPECT_EQ(c_float(0.5f), "0.5f");
  EXPECT_EQ(c_float(1.f), "1.0f");
  EXPECT_EQ(c_float(-0.f), "-0.0f");
  EXPECT_EQ(c_float(100.f), "100.0f");
  Rng rng(5);
  std::vector<float> values{std::numeric_limits<float>::min(), std::numeric_limits<float>::max(),
                            std::numeric_limits<float>::denorm_min(), 1e-8f, 3.f, 1.f / 3.f, -123456.789f};
  for (int i = 0; i < 2000; ++i) values.push_back(static_cast<float>(rng.normal() * std::pow(10.0, rng.uniform(-12, 12))));
  for (float v : values) {
    const std::string s = c_float(v);
    ASSERT_EQ(s.back(), 'f') << s;
    ASSERT_NE(s.find_first_of(".e"), std::string::npos) << s;  // "1f" would not be C
    const float back = std::strtof(s.substr(0, s.size() - 1).c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << s;
  }
}

TEST(ExportCWriter, DeclaresEachKindsFunctions) {
  Model m;
  m.kind = ModelKind::policy;
  m.source = "tiny.policy";
  m.obs_size = 3;
  m.rows = {0};
  m.net.spec = {3, {2}, 2, nn::Activation::tanh};
  m.net.params.assign(m.net.spec.param_count(), 0.25f);
  m.action_clip = 1;
  m.target_scale = {0.5f, 2.f};
  m.target_offset = {0.1f, 0.f};
  m.joint_names = {"A", "B"};
  const std::string c = c_source(m, "tiny", "rollout 0.1.0");
  for (const char* s : {"#include <math.h>", "#define TINY_OBS_SIZE 3", "#define TINY_ACTION_SIZE 2",
                        "void tiny_step(const float* obs, float* action) {",
                        "void tiny_joint_targets(const float* action, float* target) {", "tanhf", "joints, in action order: A B"})
    EXPECT_NE(c.find(s), std::string::npos) << s;
  EXPECT_EQ(c.find("#include <stdio.h>"), std::string::npos);
  EXPECT_EQ(c.find("_normalize("), std::string::npos);  // no normaliser, so no unused helper for -Werror to find
  m.kind = ModelKind::selector;
  m.history = 4;
  m.rows = {0, 2, 4};
  m.classes = {"flat", "stairs-up"};
  m.net.spec = {9, {2}, 2, nn::Activation::elu};
  m.net.params.assign(m.net.spec.param_count(), 0.25f);
  const std::string s = c_source(m, "sel", "moe-run 0.1.0");
  for (const char* want : {"#define SEL_CLASSES 2", "#define SEL_WINDOW 5", "} sel_state;", "void sel_reset(sel_state* s) {",
                           "void sel_push(sel_state* s, const float* obs) {", "int sel_classify(sel_state* s, float* probs) {",
                           "static const int sel_rows[3] = {0, 2, 4};"})
    EXPECT_NE(s.find(want), std::string::npos) << want;
  EXPECT_EQ(s.find("joint_targets"), std::string::npos);
}
