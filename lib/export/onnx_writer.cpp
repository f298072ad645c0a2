// The ONNX graph of a policy, a student, a gate or a selector: slices of the window, the normaliser, Gemm layers,
// the convolution (as a 2-D one over time x 1), pooling, the softmax and the action's joint targets.
#include "export/onnx_writer.hpp"

#include <map>
#include <set>

#include "core/text.hpp"
#include "export/onnx_graph.hpp"

namespace wh::exporter {

namespace {

using Dims = std::vector<int64_t>;
using Attr = OnnxAttribute;

// Builds one model's graph, naming every tensor after the part of the controller it belongs to.
class GraphBuilder {
 public:
  explicit GraphBuilder(const Model& m) : m_(m), g_("wheely_" + kind_name(m.kind)) {}

  OnnxGraph& graph() { return g_; }

  // The graph's inputs, and the window they make when there is a history.
  void inputs() {
    const int64_t n = m_.obs_size;
    g_.input("obs", {1, n}, "the raw observation of this control step (task order, docs/formats.md)");
    if (m_.history == 0) return;
    const int64_t h = m_.history;
    g_.input("history", {1, h * n},
             "the " + std::to_string(h) + " raw observations before this one, oldest first, row after row");
    g_.node("Concat", {"history", "obs"}, "window", {Attr::integer("axis", 1)});
    g_.node("Slice", {"window", int_const("next_history/start", n), int_const("next_history/end", (h + 1) * n),
                      int_const("axis1", 1)},
            "next_history");
    g_.output("next_history", {1, h * n}, "the history input of the next control step");
  }

  // Row r of the window (0 the oldest, history the current observation), [1, obs].
  std::string row(int r) {
    if (r == m_.history) return "obs";
    const int64_t n = m_.obs_size;
    const std::string name = "row" + std::to_string(r);
    if (rows_.count(r)) return rows_[r];
    g_.node("Slice", {"window", int_const(name + "/start", r * n), int_const(name + "/end", (r + 1) * n), int_const("axis1", 1)},
            name);
    return rows_[r] = name;
  }

  // clip((x - shift) * scale) of a [1, obs] tensor, or x itself when the normaliser is not applied.
  std::string normalize(const std::string& x, const Normalization& norm, const std::string& prefix, const std::string& out) {
    if (!norm.applied) return x;
    const int64_t n = static_cast<int64_t>(norm.shift.size());
    if (!constants_.count(prefix)) {
      g_.constant(prefix + "/shift", {1, n}, norm.shift);
      g_.constant(prefix + "/scale", {1, n}, norm.scale);
      constants_.insert(prefix);
    }
    g_.node("Sub", {x, prefix + "/shift"}, out + "/centred");
    g_.node("Mul", {out + "/centred", prefix + "/scale"}, out + "/scaled");
    return g_.node("Clip", {out + "/scaled"}, out,
                   {Attr::real("min", -norm.clip), Attr::real("max", norm.clip)});
  }

  // The MLP over x ([1, inputs]): a Gemm a layer, the hidden ones activated.
  std::string dense(const std::string& x, const Dense& d, const std::string& prefix, const std::string& out) {
    std::string h = x;
    for (size_t l = 0; l < d.layers(); ++l) {
      const int64_t in = d.layer_inputs(l), outs = d.layer_outputs(l);
      const std::string p = prefix + "/layer" + std::to_string(l);
      // nn::Mlp's weights, out x in column-major, as Gemm's B [out, in] row-major with transB (PyTorch's layout;
      // OpenCV 4.6 reads a Gemm only so).
      const float* w = d.params.data() + d.weight_offset(l);
      std::vector<float> weight(static_cast<size_t>(in * outs));
      for (int64_t o = 0; o < outs; ++o)
        for (int64_t i = 0; i < in; ++i) weight[static_cast<size_t>(o * in + i)] = w[i * outs + o];
      const auto b0 = d.params.begin() + static_cast<std::ptrdiff_t>(d.bias_offset(l));
      g_.constant(p + "/weight", {outs, in}, weight);
      g_.constant(p + "/bias", {outs}, std::vector<float>(b0, b0 + outs));
      const bool last = l + 1 == d.layers();
      const std::string y = g_.node("Gemm", {h, p + "/weight", p + "/bias"}, last ? out : p + "/linear",
                                    {Attr::integer("transB", 1)});
      h = last ? y : activate(y, d.spec.activation, p + "/activated");
    }
    return h;
  }

  // The convolution over the rows given (in their order) as [1, channels, steps, 1], activated: [1, out, T, 1].
  std::string convolution(const std::vector<std::string>& rows, const Convolution& c, const std::string& prefix) {
    const int64_t ch = c.spec.channels;
    std::vector<std::string> columns;
    g_.constant_int64(prefix + "/column_shape", {4}, {1, ch, 1, 1});
    for (size_t i = 0; i < rows.size(); ++i)
      columns.push_back(g_.node("Reshape", {rows[i], prefix + "/column_shape"}, prefix + "/column" + std::to_string(i)));
    g_.node("Concat", columns, prefix + "/input", {Attr::integer("axis", 2)});
    // nn::Conv1d's weight (oc, k, c) sits at oc + out (k channels + c); ONNX's [out, channels, kernel, 1] row-major.
    const int out = c.spec.out_channels, k = c.spec.kernel;
    std::vector<float> w(static_cast<size_t>(out) * ch * k);
    for (int oc = 0; oc < out; ++oc)
      for (int cc = 0; cc < ch; ++cc)
        for (int kk = 0; kk < k; ++kk)
          w[(static_cast<size_t>(oc) * ch + cc) * k + kk] = c.params[oc + static_cast<size_t>(out) * (kk * ch + cc)];
    g_.constant(prefix + "/weight", {out, ch, k, 1}, w);
    g_.constant(prefix + "/bias", {out}, std::vector<float>(c.params.end() - out, c.params.end()));
    g_.node("Conv", {prefix + "/input", prefix + "/weight", prefix + "/bias"}, prefix + "/linear",
            {Attr::integers("kernel_shape", {k, 1}), Attr::integers("strides", {c.spec.stride, 1})});
    return activate(prefix + "/linear", c.activation, prefix + "/activated");
  }

  std::string activate(const std::string& x, nn::Activation a, const std::string& out) {
    switch (a) {
      case nn::Activation::elu: return g_.node("Elu", {x}, out, {Attr::real("alpha", 1.f)});
      case nn::Activation::relu: return g_.node("Relu", {x}, out);
      case nn::Activation::tanh: return g_.node("Tanh", {x}, out);
    }
    return x;
  }

  // A [1, n] reshape of x.
  std::string flatten(const std::string& x, int64_t n, const std::string& out) {
    return g_.node("Reshape", {x, int_const(out + "/shape", 1, n)}, out);
  }

  // The action's joint targets: clip, then offset + scale x action; both outputs.
  void action_outputs(const std::string& action) {
    const int64_t a = m_.action_size();
    g_.output(action, {1, a}, "the controller's action (rollout's step records' action)");
    g_.node("Clip", {action}, "action_clipped", {Attr::real("min", -m_.action_clip), Attr::real("max", m_.action_clip)});
    g_.constant("joint_target/scale", {1, a}, m_.target_scale);
    g_.constant("joint_target/offset", {1, a}, m_.target_offset);
    g_.node("Mul", {"action_clipped", "joint_target/scale"}, "joint_target/scaled");
    g_.node("Add", {"joint_target/scaled", "joint_target/offset"}, "joint_target");
    g_.output("joint_target", {1, a}, "the joint targets: legs a position (rad), wheels a velocity (rad/s)");
  }

  // A one-element int64 constant (a slice bound, an axis), or a two-element one (a shape).
  std::string int_const(const std::string& name, int64_t v) {
    if (!constants_.count(name)) {
      g_.constant_int64(name, {1}, {v});
      constants_.insert(name);
    }
    return name;
  }
  std::string int_const(const std::string& name, int64_t a, int64_t b) {
    g_.constant_int64(name, {2}, {a, b});
    return name;
  }

 private:
  const Model& m_;
  OnnxGraph g_;
  std::map<int, std::string> rows_;
  std::set<std::string> constants_;
};

// The normalised rows the network reads, in its order.
std::vector<std::string> normalized_rows(GraphBuilder& b, const Model& m) {
  std::vector<std::string> out;
  for (size_t i = 0; i < m.rows.size(); ++i)
    out.push_back(b.normalize(b.row(m.rows[i]), m.norm, "normalizer", "frame" + std::to_string(i)));
  return out;
}

void policy_graph(GraphBuilder& b, const Model& m) {
  const std::string x = b.normalize("obs", m.norm, "normalizer", "frame0");
  b.action_outputs(b.dense(x, m.net, "actor", "action"));
}

void student_graph(GraphBuilder& b, const Model& m) {
  OnnxGraph& g = b.graph();
  const std::vector<std::string> rows = normalized_rows(b, m);
  const std::string features = b.convolution(rows, m.conv, "encoder");
  // The features time-major (step after step, every channel), as the head reads them.
  g.node("Transpose", {features}, "encoder/time_major", {OnnxAttribute::integers("perm", {0, 2, 1, 3})});
  const int64_t n = static_cast<int64_t>(m.conv.spec.out_channels) * m.conv.spec.out_steps();
  b.flatten("encoder/time_major", n, "encoder/features");
  g.node("Concat", {rows[0], "encoder/features"}, "head_input", {OnnxAttribute::integer("axis", 1)});
  b.action_outputs(b.dense("head_input", m.net, "actor", "action"));
}

void gate_graph(GraphBuilder& b, const Model& m) {
  OnnxGraph& g = b.graph();
  const std::vector<std::string> rows = normalized_rows(b, m);
  g.node("Concat", rows, "gate_input", {OnnxAttribute::integer("axis", 1)});
  b.dense("gate_input", m.net, "gate", "gate_logits");
  g.node("Softmax", {"gate_logits"}, "weights", {OnnxAttribute::integer("axis", 1)});
  std::vector<std::string> means;
  for (size_t e = 0; e < m.experts.size(); ++e) {
    const std::string p = "expert" + std::to_string(e);
    const std::string x = b.normalize("obs", m.experts[e].norm, p + "/normalizer", p + "/input");
    means.push_back(b.dense(x, m.experts[e].net, p, p + "/action"));
  }
  g.node("Concat", means, "expert_actions", {OnnxAttribute::integer("axis", 0)});
  g.node("MatMul", {"weights", "expert_actions"}, "action");
  b.action_outputs("action");
  g.output("weights", {1, static_cast<int64_t>(m.experts.size())},
           "the experts' weights (softmax of the gate's logits), in the order of the metadata's classes");
}

void selector_graph(GraphBuilder& b, const Model& m) {
  OnnxGraph& g = b.graph();
  const std::vector<std::string> rows = normalized_rows(b, m);
  std::string net_input = "classifier_input";
  if (!m.has_conv) {
    g.node("Concat", rows, net_input, {OnnxAttribute::integer("axis", 1)});
  } else {
    const std::string a = b.convolution(rows, m.conv, "encoder");
    const int64_t t = m.conv.spec.out_steps(), c = m.conv.spec.out_channels;
    g.node("AveragePool", {a}, "pool/mean4", {OnnxAttribute::integers("kernel_shape", {t, 1})});
    g.node("MaxPool", {a}, "pool/max4", {OnnxAttribute::integers("kernel_shape", {t, 1})});
    g.node("Slice", {a, b.int_const("pool/recent_start", t - m.recent), b.int_const("pool/recent_end", t),
                     b.int_const("axis2", 2)},
           "pool/recent_steps");
    g.node("AveragePool", {"pool/recent_steps"}, "pool/recent4", {OnnxAttribute::integers("kernel_shape", {m.recent, 1})});
    b.flatten("pool/mean4", c, "pool/mean");
    b.flatten("pool/max4", c, "pool/max");
    b.flatten("pool/recent4", c, "pool/recent");
    g.node("Concat", {"pool/mean", "pool/max", "pool/recent"}, net_input, {OnnxAttribute::integer("axis", 1)});
  }
  b.dense(net_input, m.net, "classifier", "logits");
  g.node("Softmax", {"logits"}, "probs", {OnnxAttribute::integer("axis", 1)});
  g.output("probs", {1, static_cast<int64_t>(m.classes.size())},
           "the class probabilities, in the order of the metadata's classes");
}

// A comma list.
std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}

std::string joined(const std::vector<int>& v) {
  std::vector<std::string> s;
  for (int x : v) s.push_back(std::to_string(x));
  return joined(s);
}

}  // namespace

std::string onnx_model(const Model& m, const std::string& producer) {
  GraphBuilder b(m);
  b.inputs();
  switch (m.kind) {
    case ModelKind::policy: policy_graph(b, m); break;
    case ModelKind::student: student_graph(b, m); break;
    case ModelKind::gate: gate_graph(b, m); break;
    case ModelKind::selector: selector_graph(b, m); break;
  }
  std::vector<std::pair<std::string, std::string>> meta{
      {"wheely.kind", kind_name(m.kind)},
      {"wheely.source", m.source},
      {"wheely.obs_size", std::to_string(m.obs_size)},
      {"wheely.history", std::to_string(m.history)},
      {"wheely.rows", joined(m.rows)},
      {"wheely.control_dt", number_text(m.control_dt)},
  };
  if (!m.classes.empty()) meta.emplace_back("wheely.classes", joined(m.classes));
  if (m.kind != ModelKind::selector) meta.emplace_back("wheely.joint_names", joined(m.joint_names));
  const size_t space = producer.find(' ');
  const std::string doc = "The Wheely " + kind_name(m.kind) + " " + m.source +
                          " (inputs, outputs and the history's layout: docs/formats.md, \"Exported controllers\")";
  return b.graph().model_bytes(producer.substr(0, space), space == std::string::npos ? "" : producer.substr(space + 1),
                               doc, meta);
}

}  // namespace wh::exporter
