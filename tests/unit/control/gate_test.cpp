// A gate's experts (lib/control/gate): replacing one kind's expert keeps the others and their order, and a kind the
// gate lacks or an expert of another setup is refused by name.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "control/gate.hpp"
#include "core/error.hpp"
#include "io/bad_value.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::control;

namespace {

std::vector<GateExpert> experts(const std::vector<std::string>& kinds, const std::string& file_of = "") {
  std::vector<std::string> specs;
  for (const std::string& k : kinds) specs.push_back(k + "=" + test::shipped((file_of.empty() ? k : file_of) + ".policy"));
  return load_gate_experts(specs);
}

}  // namespace

TEST(ControlGate, ReplacingAnExpertKeepsTheOthersAndTheirOrder) {
  auto out = replace_gate_experts(experts({"flat", "stairs-up", "rough-down"}), experts({"stairs-up"}, "slope-up"));
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(terrain::kind_name(out[0].kind), std::string("flat"));
  EXPECT_EQ(terrain::kind_name(out[1].kind), std::string("stairs-up"));
  EXPECT_EQ(terrain::kind_name(out[2].kind), std::string("rough-down"));
  EXPECT_EQ(out[0].source, test::shipped("flat.policy"));
  EXPECT_EQ(out[1].source, test::shipped("slope-up.policy"));
  EXPECT_EQ(out[1].bytes, test::read_file(test::shipped("slope-up.policy")));
  EXPECT_EQ(out[2].bytes, test::read_file(test::shipped("rough-down.policy")));
  // No replacement: the gate's experts as they were.
  auto same = replace_gate_experts(experts({"flat", "stairs-up"}), {});
  EXPECT_EQ(same[1].source, test::shipped("stairs-up.policy"));
}

TEST(ControlGate, ReplacingRefusesAKindTheGateLacksAndAnotherRobotsExpert) {
  std::string key;
  try {
    replace_gate_experts(experts({"flat", "stairs-up"}), experts({"rough-down"}));
  } catch (const BadValue& e) {
    key = e.key;
    EXPECT_NE(std::string(e.what()).find("the gate has no expert of this kind to replace"), std::string::npos) << e.what();
  }
  EXPECT_EQ(key, "gate-expert");
  std::vector<GateExpert> go2w = load_gate_experts({"flat=" + test::shipped("go2w/flat.policy")});
  const std::string msg = test::error_of([&] { replace_gate_experts(experts({"flat", "stairs-up"}), go2w); });
  EXPECT_NE(msg.find("trained on another robot than the gate's first expert"), std::string::npos) << msg;
}
