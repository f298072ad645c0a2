// The ONNX graph builder: onnx.proto's messages (ModelProto, GraphProto, NodeProto, TensorProto, ValueInfoProto)
// written field by field with the field numbers of ONNX 1.12's onnx.proto.
#include "export/onnx_graph.hpp"

#include "core/error.hpp"
#include "export/protobuf.hpp"

namespace wh::exporter {

namespace {

// onnx.proto's TensorProto.DataType and AttributeProto.AttributeType values used here.
constexpr int kFloat = 1, kInt64 = 7;
constexpr int kAttrFloat = 1, kAttrInt = 2, kAttrInts = 7;

// A ValueInfoProto: name, then a float32 tensor type of fixed dims, then the doc string.
std::string value_info(const std::string& name, const std::vector<int64_t>& dims, const std::string& doc) {
  ProtoWriter shape;
  for (int64_t d : dims) {
    ProtoWriter dim;
    dim.int_field(1, d);  // Dimension.dim_value
    shape.message_field(1, dim);
  }
  ProtoWriter tensor;
  tensor.int_field(1, kFloat);  // TypeProto.Tensor.elem_type
  tensor.message_field(2, shape);
  ProtoWriter type;
  type.message_field(1, tensor);  // TypeProto.tensor_type
  ProtoWriter v;
  v.bytes_field(1, name);
  v.message_field(2, type);
  if (!doc.empty()) v.bytes_field(3, doc);
  return v.bytes();
}

}  // namespace

OnnxAttribute OnnxAttribute::integer(std::string name, int64_t v) {
  OnnxAttribute a;
  a.name = std::move(name);
  a.type = Type::integer;
  a.i = v;
  return a;
}

OnnxAttribute OnnxAttribute::integers(std::string name, std::vector<int64_t> v) {
  OnnxAttribute a;
  a.name = std::move(name);
  a.type = Type::integers;
  a.ints = std::move(v);
  return a;
}

OnnxAttribute OnnxAttribute::real(std::string name, float v) {
  OnnxAttribute a;
  a.name = std::move(name);
  a.type = Type::real;
  a.f = v;
  return a;
}

void OnnxGraph::define(const std::string& name) {
  if (!defined_.insert(name).second) throw Error("onnx export: tensor '" + name + "' defined twice");
}

std::string OnnxGraph::constant(const std::string& name, const std::vector<int64_t>& dims,
                                const std::vector<float>& values) {
  define(name);
  ProtoWriter t;
  for (int64_t d : dims) t.int_field(1, d);  // dims
  t.int_field(2, kFloat);                    // data_type
  t.bytes_field(8, name);                    // name
  std::string raw;
  raw.reserve(values.size() * 4);
  for (float v : values) append_float_le(raw, v);
  t.bytes_field(9, raw);  // raw_data, little-endian
  initializers_.push_back(t.bytes());
  return name;
}

std::string OnnxGraph::constant_int64(const std::string& name, const std::vector<int64_t>& dims,
                                      const std::vector<int64_t>& values) {
  define(name);
  ProtoWriter t;
  for (int64_t d : dims) t.int_field(1, d);
  t.int_field(2, kInt64);
  t.bytes_field(8, name);
  std::string raw;
  for (int64_t v : values)
    for (int i = 0; i < 8; ++i) raw.push_back(static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xff));
  t.bytes_field(9, raw);
  initializers_.push_back(t.bytes());
  return name;
}

std::string OnnxGraph::node(const std::string& op, const std::vector<std::string>& inputs, const std::string& output,
                            const std::vector<OnnxAttribute>& attributes) {
  for (const std::string& in : inputs)
    if (!defined_.count(in)) throw Error("onnx export: node " + output + " reads the undefined tensor '" + in + "'");
  define(output);
  ProtoWriter n;
  for (const std::string& in : inputs) n.bytes_field(1, in);
  n.bytes_field(2, output);
  n.bytes_field(3, output);  // the node is named after what it computes
  n.bytes_field(4, op);
  for (const OnnxAttribute& a : attributes) {
    ProtoWriter m;
    m.bytes_field(1, a.name);
    switch (a.type) {
      case OnnxAttribute::Type::integer:
        m.int_field(3, a.i);
        m.int_field(20, kAttrInt);
        break;
      case OnnxAttribute::Type::integers:
        for (int64_t v : a.ints) m.int_field(8, v);
        m.int_field(20, kAttrInts);
        break;
      case OnnxAttribute::Type::real:
        m.float_field(2, a.f);
        m.int_field(20, kAttrFloat);
        break;
    }
    n.message_field(5, m);
  }
  nodes_.push_back(n.bytes());
  return output;
}

void OnnxGraph::input(const std::string& name, const std::vector<int64_t>& dims, const std::string& doc) {
  define(name);
  inputs_.push_back(value_info(name, dims, doc));
}

void OnnxGraph::output(const std::string& name, const std::vector<int64_t>& dims, const std::string& doc) {
  if (!defined_.count(name)) throw Error("onnx export: output '" + name + "' is computed by no node");
  outputs_.push_back(value_info(name, dims, doc));
}

std::string OnnxGraph::model_bytes(const std::string& producer, const std::string& producer_version,
                                   const std::string& doc,
                                   const std::vector<std::pair<std::string, std::string>>& metadata) const {
  ProtoWriter g;
  for (const std::string& n : nodes_) g.bytes_field(1, n);  // GraphProto.node
  g.bytes_field(2, name_);
  for (const std::string& t : initializers_) g.bytes_field(5, t);
  for (const std::string& v : inputs_) g.bytes_field(11, v);
  for (const std::string& v : outputs_) g.bytes_field(12, v);
  ProtoWriter opset;
  opset.bytes_field(1, "");  // the default domain, ai.onnx
  opset.int_field(2, kOnnxOpset);
  ProtoWriter m;
  m.int_field(1, kOnnxIrVersion);
  m.bytes_field(2, producer);
  m.bytes_field(3, producer_version);
  m.bytes_field(6, doc);
  m.message_field(7, g);
  m.message_field(8, opset);
  for (const auto& [key, value] : metadata) {
    ProtoWriter e;
    e.bytes_field(1, key);
    e.bytes_field(2, value);
    m.message_field(14, e);
  }
  return m.bytes();
}

}  // namespace wh::exporter
