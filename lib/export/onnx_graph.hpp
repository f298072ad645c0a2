// An ONNX model being built and its file: named constants (initializers), nodes of the default operator set, the
// graph's inputs and outputs, serialised as onnx.proto's ModelProto (IR version 5, opset 10) in protobuf's wire
// format. Opset 10 because OpenCV 4.6, the evaluator the tests run the files with, reads Clip only with its bounds
// as attributes, as opsets 6 to 10 have them.
#pragma once
#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace wh::exporter {

inline constexpr int kOnnxIrVersion = 5;
inline constexpr int kOnnxOpset = 10;

// An attribute of a node: one integer, a list of integers or one float.
struct OnnxAttribute {
  enum class Type { integer, integers, real };
  std::string name;
  Type type = Type::integer;
  int64_t i = 0;
  std::vector<int64_t> ints;
  float f = 0;

  static OnnxAttribute integer(std::string name, int64_t v);
  static OnnxAttribute integers(std::string name, std::vector<int64_t> v);
  static OnnxAttribute real(std::string name, float v);
};

class OnnxGraph {
 public:
  explicit OnnxGraph(std::string name) : name_(std::move(name)) {}

  // A float32 constant of shape dims (values row-major); returns its name.
  std::string constant(const std::string& name, const std::vector<int64_t>& dims, const std::vector<float>& values);
  // An int64 constant (shapes, slice bounds); returns its name.
  std::string constant_int64(const std::string& name, const std::vector<int64_t>& dims,
                             const std::vector<int64_t>& values);
  // A node of operator `op` computing the tensor `output` from `inputs`; returns output.
  std::string node(const std::string& op, const std::vector<std::string>& inputs, const std::string& output,
                   const std::vector<OnnxAttribute>& attributes = {});
  // A graph input or output: a float32 tensor of fixed shape, with what it holds.
  void input(const std::string& name, const std::vector<int64_t>& dims, const std::string& doc);
  void output(const std::string& name, const std::vector<int64_t>& dims, const std::string& doc);

  // The whole ModelProto: the producer, the model's description and its metadata (key, value pairs).
  std::string model_bytes(const std::string& producer, const std::string& producer_version, const std::string& doc,
                          const std::vector<std::pair<std::string, std::string>>& metadata) const;

 private:
  // Throws Error when a tensor of this name exists (every tensor is defined once).
  void define(const std::string& name);

  std::string name_;
  std::set<std::string> defined_;
  std::vector<std::string> nodes_, initializers_, inputs_, outputs_;  // each a serialised message
};

}  // namespace wh::exporter
