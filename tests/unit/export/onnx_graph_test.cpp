// The ONNX graph builder (lib/export/onnx_graph): the ModelProto's leading fields, and the graphs it refuses to
// write (a tensor defined twice, a node reading nothing defined, an output no node computes).
#include <gtest/gtest.h>

#include <string>

#include "export/onnx_graph.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::exporter;

TEST(ExportOnnxGraph, ModelStartsWithItsIrVersionAndHoldsItsOpsetAndNames) {
  OnnxGraph g("tiny");
  g.input("x", {1, 2}, "the input");
  g.constant("w", {2, 1}, {0.5f, -2.f});
  g.node("MatMul", {"x", "w"}, "y");
  g.output("y", {1, 1}, "the output");
  const std::string b = g.model_bytes("rollout", "0.1.0", "a tiny model", {{"wheely.kind", "policy"}});
  ASSERT_GE(b.size(), 2u);
  EXPECT_EQ(b[0], 0x08);  // ModelProto.ir_version, a varint
  EXPECT_EQ(b[1], kOnnxIrVersion);
  // The opset import, { domain: "", version: 10 }, and every name and the metadata are in the bytes.
  EXPECT_NE(b.find(std::string("\x42\x04\x0a\x00\x10", 5) + static_cast<char>(kOnnxOpset)), std::string::npos);
  for (const char* s : {"rollout", "0.1.0", "a tiny model", "wheely.kind", "MatMul", "the input", "tiny"})
    EXPECT_NE(b.find(s), std::string::npos) << s;
  // The constant's raw data: 0.5f and -2.0f little-endian.
  EXPECT_NE(b.find(std::string("\x00\x00\x00\x3f\x00\x00\x00\xc0", 8)), std::string::npos);
}

TEST(ExportOnnxGraph, RefusesATensorDefinedTwiceAnUndefinedInputAndAnUncomputedOutput) {
  OnnxGraph g("bad");
  g.input("x", {1, 2}, "");
  EXPECT_NE(test::error_of([&] { g.constant("x", {1}, {1.f}); }).find("'x' defined twice"), std::string::npos);
  EXPECT_NE(test::error_of([&] { g.node("Relu", {"nothing"}, "y"); }).find("undefined tensor 'nothing'"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { g.output("z", {1, 2}, ""); }).find("'z' is computed by no node"), std::string::npos);
}
