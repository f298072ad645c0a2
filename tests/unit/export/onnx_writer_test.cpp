// The ONNX writer (lib/export/onnx_writer): each shipped kind's graph read back field by field (a protobuf reader
// of the few fields needed, here): its inputs, outputs, operators and metadata. That the graphs compute the
// controllers' actions is tests/e2e/export.bats's (onnx's checker, OpenCV's importer).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "control/gate.hpp"
#include "control/policy.hpp"
#include "export/onnx_writer.hpp"
#include "selector/selector.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::exporter;

namespace {

using wh::test::shipped;

// The length-delimited fields of a message, by field number (varints and fixed fields skipped).
std::multimap<int, std::string> fields(const std::string& m) {
  std::multimap<int, std::string> out;
  size_t at = 0;
  auto varint = [&] {
    uint64_t v = 0;
    for (int shift = 0; at < m.size(); shift += 7) {
      const auto b = static_cast<unsigned char>(m[at++]);
      v |= static_cast<uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) break;
    }
    return v;
  };
  while (at < m.size()) {
    const uint64_t key = varint();
    const int field = static_cast<int>(key >> 3), type = static_cast<int>(key & 7);
    if (type == 0) varint();
    else if (type == 5) at += 4;
    else if (type == 1) at += 8;
    else if (type == 2) {
      const size_t n = varint();
      out.emplace(field, m.substr(at, n));
      at += n;
    } else {
      ADD_FAILURE() << "wire type " << type;
      break;
    }
  }
  return out;
}

std::vector<std::string> all(const std::multimap<int, std::string>& f, int field) {
  std::vector<std::string> v;
  for (auto [a, b] = f.equal_range(field); a != b; ++a) v.push_back(a->second);
  return v;
}

struct Graph {
  std::vector<std::string> inputs, outputs, ops;
  std::map<std::string, std::string> metadata;
};

Graph read_graph(const std::string& model) {
  const auto m = fields(model);
  Graph g;
  const auto graph = fields(all(m, 7).at(0));
  for (const std::string& v : all(graph, 11)) g.inputs.push_back(all(fields(v), 1).at(0));
  for (const std::string& v : all(graph, 12)) g.outputs.push_back(all(fields(v), 1).at(0));
  for (const std::string& n : all(graph, 1)) g.ops.push_back(all(fields(n), 4).at(0));
  for (const std::string& e : all(m, 14)) g.metadata[all(fields(e), 1).at(0)] = all(fields(e), 2).at(0);
  return g;
}

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

}  // namespace

TEST(ExportOnnxWriter, APolicyTakesTheObservationAndGivesItsActionAndJointTargets) {
  const Graph g = read_graph(onnx_model(from_policy(*control::read_policy(shipped("flat.policy"))), "rollout 0.1.0"));
  EXPECT_EQ(g.inputs, std::vector<std::string>{"obs"});
  EXPECT_EQ(g.outputs, (std::vector<std::string>{"action", "joint_target"}));
  EXPECT_EQ(std::count(g.ops.begin(), g.ops.end(), "Gemm"), 4);  // the actor's four layers
  for (const char* op : {"Sub", "Mul", "Clip", "Elu", "Add"}) EXPECT_TRUE(has(g.ops, op)) << op;
  EXPECT_EQ(g.metadata.at("wheely.kind"), "policy");
  EXPECT_EQ(g.metadata.at("wheely.history"), "0");
  EXPECT_EQ(g.metadata.at("wheely.joint_names").substr(0, 12), "FL_HU,FL_HL,");
}

TEST(ExportOnnxWriter, TheStudentAndTheGateTakeTheHistoryAndGiveTheNextOne) {
  const Graph s = read_graph(onnx_model(from_policy(*control::read_policy(shipped("student.policy"))), "rollout 0.1.0"));
  EXPECT_EQ(s.inputs, (std::vector<std::string>{"obs", "history"}));
  EXPECT_TRUE(has(s.outputs, "next_history"));
  for (const char* op : {"Concat", "Slice", "Conv", "Transpose", "Reshape"}) EXPECT_TRUE(has(s.ops, op)) << op;
  EXPECT_EQ(s.metadata.at("wheely.rows"), "25,20,15,10,5,0");  // the current observation first, 5 steps apart
  const Graph g = read_graph(onnx_model(from_gate(*control::read_gate(shipped("gate.gate"))), "moe-run 0.1.0"));
  EXPECT_EQ(g.inputs, (std::vector<std::string>{"obs", "history"}));
  EXPECT_TRUE(has(g.outputs, "weights"));
  EXPECT_TRUE(has(g.ops, "Softmax"));
  EXPECT_TRUE(has(g.ops, "MatMul"));
  EXPECT_EQ(std::count(g.ops.begin(), g.ops.end(), "Gemm"), 3 + 7 * 4);  // the gate's layers and each expert's
  EXPECT_EQ(g.metadata.at("wheely.classes"), "flat,stairs-up,stairs-down,slope-up,slope-down,rough-up,rough-down");
}

TEST(ExportOnnxWriter, TheSelectorGivesProbabilitiesFromItsWholeWindow) {
  const Graph g = read_graph(onnx_model(from_selector(*selector::read_selector(shipped("terrain.selector"))), "moe-run 0.1.0"));
  EXPECT_EQ(g.inputs, (std::vector<std::string>{"obs", "history"}));
  EXPECT_EQ(g.outputs, (std::vector<std::string>{"next_history", "probs"}));
  for (const char* op : {"Conv", "AveragePool", "MaxPool", "Softmax"}) EXPECT_TRUE(has(g.ops, op)) << op;
  EXPECT_FALSE(has(g.outputs, "joint_target"));
  EXPECT_EQ(g.metadata.at("wheely.history"), "249");
  EXPECT_EQ(g.metadata.at("wheely.rows").substr(0, 5), "4,9,1");  // every fifth row, ending at the newest
}
