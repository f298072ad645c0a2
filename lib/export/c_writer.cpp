// The C99 source of a policy, a student, a gate or a selector: arrays, one function per network, the step.
#include "export/c_writer.hpp"

#include <cctype>
#include <cstdio>
#include <sstream>

#include "core/text.hpp"

namespace wh::exporter {

namespace {

// Writes one model's C text; every identifier starts with the model's name.
class CWriter {
 public:
  CWriter(const Model& m, std::string name) : m_(m), n_(std::move(name)) {
    for (char c : n_) upper_ += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }

  std::string text(const std::string& producer) {
    header(producer);
    helpers();
    if (m_.norm.applied) normalizer_arrays(m_.norm, n_ + "_norm");
    if (m_.has_conv) conv_arrays();
    dense_function(m_.net, n_ + "_net");
    for (size_t e = 0; e < m_.experts.size(); ++e) {
      const std::string p = n_ + "_expert" + std::to_string(e);
      if (m_.experts[e].norm.applied) normalizer_arrays(m_.experts[e].norm, p + "_norm");
      dense_function(m_.experts[e].net, p);
    }
    if (m_.history > 0) state();
    switch (m_.kind) {
      case ModelKind::policy: policy_step(); break;
      case ModelKind::student: student_step(); break;
      case ModelKind::gate: gate_step(); break;
      case ModelKind::selector: selector_classify(); break;
    }
    if (m_.kind != ModelKind::selector) joint_targets();
    return o_.str();
  }

 private:
  void header(const std::string& producer) {
    const std::string kind = kind_name(m_.kind);
    o_ << "/* " << n_ << ".c: the Wheely " << kind << " " << m_.source << " as one C99 file, written by " << producer
       << ".\n * No dependency but <math.h>; the weights are static const arrays. The observation ("
       << m_.obs_size << " floats),\n * the action, the history and the joint targets: docs/formats.md, "
       << "\"Exported controllers\".\n *\n";
    // One usage line: the call, padded, then when it is made.
    auto usage = [&](const std::string& call, const std::string& when) {
      o_ << " *   " << call;
      if (!when.empty()) o_ << std::string(call.size() < 44 ? 44 - call.size() : 1, ' ') << when;
      o_ << "\n";
    };
    if (m_.kind == ModelKind::policy) {
      usage("float action[" + upper_ + "_ACTION_SIZE], target[" + upper_ + "_ACTION_SIZE];", "");
      usage(n_ + "_step(obs, action);", "each control step");
    } else {
      usage(n_ + "_state s;", "");
      usage(n_ + "_reset(&s);", "at an episode's start");
    }
    if (m_.kind == ModelKind::selector) {
      usage(n_ + "_push(&s, obs);", "each control step");
      usage("whole = " + n_ + "_classify(&s, probs);", "when a selection is due (1: a whole window seen)");
    } else {
      if (m_.kind != ModelKind::policy) usage(n_ + "_step(&s, obs, action);", "each control step");
      usage(n_ + "_joint_targets(action, target);", "legs: rad, wheels: rad/s");
    }
    if (m_.kind == ModelKind::gate) o_ << " *   s.weights[k]: the experts' weights of the last step\n";
    o_ << " */\n#include <math.h>\n\n";
    o_ << "#define " << upper_ << "_OBS_SIZE " << m_.obs_size << "\n";
    if (m_.kind == ModelKind::selector) {
      o_ << "#define " << upper_ << "_CLASSES " << m_.classes.size() << "\n";
    } else {
      o_ << "#define " << upper_ << "_ACTION_SIZE " << m_.action_size() << "\n";
    }
    if (m_.history > 0) o_ << "#define " << upper_ << "_WINDOW " << m_.history + 1 << " /* rows the state keeps */\n";
    if (m_.kind == ModelKind::gate) o_ << "#define " << upper_ << "_EXPERTS " << m_.experts.size() << "\n";
    if (!m_.classes.empty()) {
      o_ << "/* " << (m_.kind == ModelKind::gate ? "experts" : "classes") << ", in output order:";
      for (const std::string& c : m_.classes) o_ << " " << c;
      o_ << " */\n";
    }
    if (m_.kind != ModelKind::selector) {
      o_ << "/* joints, in action order:";
      for (const std::string& j : m_.joint_names) o_ << " " << j;
      o_ << " */\n";
    }
    o_ << "\n";
  }

  void helpers() {
    const std::string& n = n_;
    // nn::Mlp's layer: y = W x + b, W out x in column-major, summed over the inputs in order.
    o_ << "static void " << n << "_dense(const float* w, const float* b, int in, int out, const float* x, float* y) {\n"
       << "  int i, o;\n"
       << "  for (o = 0; o < out; ++o) y[o] = 0.0f;\n"
       << "  for (i = 0; i < in; ++i) {\n"
       << "    const float xi = x[i];\n"
       << "    const float* wi = w + i * out;\n"
       << "    for (o = 0; o < out; ++o) y[o] += wi[o] * xi;\n"
       << "  }\n"
       << "  for (o = 0; o < out; ++o) y[o] += b[o];\n"
       << "}\n\n";
    bool activates = m_.has_conv || !m_.net.spec.hidden.empty(), normalizes = m_.norm.applied;
    for (const ExpertNet& e : m_.experts) {
      activates = activates || !e.net.spec.hidden.empty();
      normalizes = normalizes || e.norm.applied;
    }
    if (activates)
      o_ << "static void " << n << "_activate(float* y, int count, int kind) {\n"
       << "  int i;\n"
       << "  for (i = 0; i < count; ++i) {\n"
       << "    if (kind == 0) y[i] = y[i] > 0.0f ? y[i] : expm1f(y[i]);\n"
       << "    else if (kind == 1) y[i] = y[i] > 0.0f ? y[i] : 0.0f;\n"
       << "    else y[i] = tanhf(y[i]);\n"
       << "  }\n"
       << "}\n\n";
    if (normalizes)
      o_ << "static void " << n << "_normalize(const float* shift, const float* scale, float clip, const float* x, float* y, int count) {\n"
         << "  int i;\n"
         << "  for (i = 0; i < count; ++i) {\n"
         << "    const float v = (x[i] - shift[i]) * scale[i];\n"
         << "    y[i] = v < -clip ? -clip : (v > clip ? clip : v);\n"
         << "  }\n"
         << "}\n\n";
    if (m_.has_conv)
      // nn::Conv1d: output step s reads the stretch of kernel rows from s x stride; weight (oc, p) at oc + out p.
      o_ << "static void " << n << "_conv(const float* w, const float* b, int channels, int out, int kernel, int stride, int steps,\n"
         << "                   const float* x, float* y) {\n"
         << "  int s, p, oc;\n"
         << "  for (s = 0; s < steps; ++s) {\n"
         << "    const float* patch = x + s * stride * channels;\n"
         << "    float* ys = y + s * out;\n"
         << "    for (oc = 0; oc < out; ++oc) ys[oc] = 0.0f;\n"
         << "    for (p = 0; p < kernel * channels; ++p) {\n"
         << "      const float xp = patch[p];\n"
         << "      const float* wp = w + p * out;\n"
         << "      for (oc = 0; oc < out; ++oc) ys[oc] += wp[oc] * xp;\n"
         << "    }\n"
         << "    for (oc = 0; oc < out; ++oc) ys[oc] += b[oc];\n"
         << "  }\n"
         << "}\n\n";
    if (m_.kind == ModelKind::gate || m_.kind == ModelKind::selector)
      o_ << "static void " << n << "_softmax(const float* z, float* p, int count) {\n"
         << "  int i;\n"
         << "  float top = z[0], sum = 0.0f;\n"
         << "  for (i = 1; i < count; ++i) top = z[i] > top ? z[i] : top;\n"
         << "  for (i = 0; i < count; ++i) {\n"
         << "    p[i] = expf(z[i] - top);\n"
         << "    sum += p[i];\n"
         << "  }\n"
         << "  for (i = 0; i < count; ++i) p[i] /= sum;\n"
         << "}\n\n";
  }

  void array(const std::string& name, const float* v, size_t count) {
    o_ << "static const float " << name << "[" << count << "] = {";
    for (size_t i = 0; i < count; ++i) {
      if (i % 8 == 0) o_ << "\n  ";
      o_ << c_float(v[i]) << (i + 1 == count ? "" : i % 8 == 7 ? "," : ", ");
    }
    o_ << "\n};\n";
  }

  void normalizer_arrays(const Normalization& norm, const std::string& p) {
    array(p + "_shift", norm.shift.data(), norm.shift.size());
    array(p + "_scale", norm.scale.data(), norm.scale.size());
    o_ << "\n";
  }

  void conv_arrays() {
    const size_t weights = m_.conv.params.size() - static_cast<size_t>(m_.conv.spec.out_channels);
    array(n_ + "_conv_w", m_.conv.params.data(), weights);
    array(n_ + "_conv_b", m_.conv.params.data() + weights, static_cast<size_t>(m_.conv.spec.out_channels));
    o_ << "\n";
  }

  static int activation_code(nn::Activation a) { return a == nn::Activation::elu ? 0 : a == nn::Activation::relu ? 1 : 2; }

  // The network's arrays and `static void P(const float* x, float* y)`.
  void dense_function(const Dense& d, const std::string& p) {
    for (size_t l = 0; l < d.layers(); ++l) {
      const size_t w = static_cast<size_t>(d.layer_inputs(l)) * d.layer_outputs(l);
      array(p + "_w" + std::to_string(l), d.params.data() + d.weight_offset(l), w);
      array(p + "_b" + std::to_string(l), d.params.data() + d.bias_offset(l), static_cast<size_t>(d.layer_outputs(l)));
    }
    o_ << "\nstatic void " << p << "(const float* x, float* y) {\n";
    for (size_t l = 0; l + 1 < d.layers(); ++l) o_ << "  float h" << l << "[" << d.layer_outputs(l) << "];\n";
    for (size_t l = 0; l < d.layers(); ++l) {
      const std::string in = l == 0 ? "x" : "h" + std::to_string(l - 1);
      const bool last = l + 1 == d.layers();
      const std::string out = last ? "y" : "h" + std::to_string(l);
      o_ << "  " << n_ << "_dense(" << p << "_w" << l << ", " << p << "_b" << l << ", " << d.layer_inputs(l) << ", "
         << d.layer_outputs(l) << ", " << in << ", " << out << ");\n";
      if (!last) o_ << "  " << n_ << "_activate(" << out << ", " << d.layer_outputs(l) << ", " << activation_code(d.spec.activation) << ");\n";
    }
    o_ << "}\n\n";
  }

  // The history's ring, reset, push and row access.
  void state() {
    const std::string& n = n_;
    const std::string w = upper_ + "_WINDOW", s = upper_ + "_OBS_SIZE";
    o_ << "/* The last " << upper_ << "_WINDOW raw observations, a ring; newest: rows[head]. */\n"
       << "typedef struct {\n"
       << "  float rows[" << w << "][" << s << "];\n"
       << "  int head;\n"
       << "  int seen; /* observations pushed since the reset, up to " << w << " */\n";
    if (m_.kind == ModelKind::gate) o_ << "  float weights[" << upper_ << "_EXPERTS]; /* the experts' weights of the last step */\n";
    if (m_.kind == ModelKind::selector) {
      // The classifier's work buffers, kept here rather than on a microcontroller's small stack.
      o_ << "  float input[" << m_.rows.size() * static_cast<size_t>(m_.obs_size) << "]; /* work: the rows read, normalised */\n";
      if (m_.has_conv) o_ << "  float conv[" << m_.conv.spec.out_channels * m_.conv.spec.out_steps() << "]; /* work: the convolution */\n";
    }
    o_ << "} " << n << "_state;\n\n";
    o_ << "void " << n << "_reset(" << n << "_state* s) {\n"
       << "  s->head = 0;\n"
       << "  s->seen = 0;\n"
       << "}\n\n";
    // The first observation of an episode fills the whole window (control::FrameHistory::start).
    o_ << (m_.kind == ModelKind::selector ? "" : "static ") << "void " << n << "_push(" << n << "_state* s, const float* obs) {\n"
       << "  int r, i;\n"
       << "  if (s->seen == 0) {\n"
       << "    for (r = 0; r < " << w << "; ++r)\n"
       << "      for (i = 0; i < " << s << "; ++i) s->rows[r][i] = obs[i];\n"
       << "    s->head = 0;\n"
       << "  } else {\n"
       << "    s->head = (s->head + 1) % " << w << ";\n"
       << "    for (i = 0; i < " << s << "; ++i) s->rows[s->head][i] = obs[i];\n"
       << "  }\n"
       << "  if (s->seen < " << w << ") ++s->seen;\n"
       << "}\n\n";
    o_ << "/* Row r of the window: 0 the oldest, " << w << " - 1 the newest. */\n"
       << "static const float* " << n << "_row(const " << n << "_state* s, int r) {\n"
       << "  return s->rows[(s->head + 1 + r) % " << w << "];\n"
       << "}\n\n";
    o_ << "static const int " << n << "_rows[" << m_.rows.size() << "] = {";
    for (size_t i = 0; i < m_.rows.size(); ++i) o_ << (i ? ", " : "") << m_.rows[i];
    o_ << "};\n\n";
  }

  // Writes the normalised rows the network reads into `input` (rows x obs floats).
  void read_rows(const std::string& indent) {
    const std::string s = upper_ + "_OBS_SIZE";
    o_ << indent << "for (f = 0; f < " << m_.rows.size() << "; ++f)\n";
    if (m_.norm.applied)
      o_ << indent << "  " << n_ << "_normalize(" << n_ << "_norm_shift, " << n_ << "_norm_scale, " << c_float(m_.norm.clip)
         << ", " << n_ << "_row(s, " << n_ << "_rows[f]), input + f * " << s << ", " << s << ");\n";
    else
      o_ << indent << "  for (i = 0; i < " << s << "; ++i) input[f * " << s << " + i] = " << n_ << "_row(s, " << n_
         << "_rows[f])[i];\n";
  }

  void policy_step() {
    o_ << "void " << n_ << "_step(const float* obs, float* action) {\n";
    if (m_.norm.applied) {
      o_ << "  float input[" << upper_ << "_OBS_SIZE];\n"
         << "  " << n_ << "_normalize(" << n_ << "_norm_shift, " << n_ << "_norm_scale, " << c_float(m_.norm.clip)
         << ", obs, input, " << upper_ << "_OBS_SIZE);\n"
         << "  " << n_ << "_net(input, action);\n";
    } else {
      o_ << "  " << n_ << "_net(obs, action);\n";
    }
    o_ << "}\n\n";
  }

  void student_step() {
    const nn::Conv1dSpec& c = m_.conv.spec;
    const int features = c.out_channels * c.out_steps(), obs = m_.obs_size;
    o_ << "void " << n_ << "_step(" << n_ << "_state* s, const float* obs, float* action) {\n"
       << "  float input[" << m_.rows.size() * static_cast<size_t>(obs) << "];\n"
       << "  float head[" << obs + features << "];\n"
       << "  int f, i;\n"
       << "  " << n_ << "_push(s, obs);\n";
    read_rows("  ");
    o_ << "  /* the head reads the current row, then the convolution's activated features, step after step */\n"
       << "  for (i = 0; i < " << obs << "; ++i) head[i] = input[i];\n"
       << "  " << n_ << "_conv(" << n_ << "_conv_w, " << n_ << "_conv_b, " << c.channels << ", " << c.out_channels << ", "
       << c.kernel << ", " << c.stride << ", " << c.out_steps() << ", input, head + " << obs << ");\n"
       << "  " << n_ << "_activate(head + " << obs << ", " << features << ", " << activation_code(m_.conv.activation) << ");\n"
       << "  " << n_ << "_net(head, action);\n"
       << "}\n\n";
  }

  void gate_step() {
    const size_t k = m_.experts.size();
    const int a = m_.action_size();
    o_ << "void " << n_ << "_step(" << n_ << "_state* s, const float* obs, float* action) {\n"
       << "  float input[" << m_.rows.size() * static_cast<size_t>(m_.obs_size) << "];\n"
       << "  float logits[" << k << "], x[" << upper_ << "_OBS_SIZE], mean[" << a << "];\n"
       << "  int f, i;\n"
       << "  " << n_ << "_push(s, obs);\n";
    read_rows("  ");
    o_ << "  " << n_ << "_net(input, logits);\n"
       << "  " << n_ << "_softmax(logits, s->weights, " << k << ");\n"
       << "  for (i = 0; i < " << a << "; ++i) action[i] = 0.0f;\n";
    for (size_t e = 0; e < k; ++e) {
      const std::string p = n_ + "_expert" + std::to_string(e);
      o_ << "  if (s->weights[" << e << "] != 0.0f) { /* " << m_.experts[e].kind << " */\n";
      if (m_.experts[e].norm.applied) {
        o_ << "    " << n_ << "_normalize(" << p << "_norm_shift, " << p << "_norm_scale, " << c_float(m_.experts[e].norm.clip)
           << ", obs, x, " << upper_ << "_OBS_SIZE);\n"
           << "    " << p << "(x, mean);\n";
      } else {
        o_ << "    " << p << "(obs, mean);\n";
      }
      o_ << "    for (i = 0; i < " << a << "; ++i) action[i] += s->weights[" << e << "] * mean[i];\n"
         << "  }\n";
    }
    o_ << "}\n\n";
  }

  void selector_classify() {
    o_ << "int " << n_ << "_classify(" << n_ << "_state* s, float* probs) {\n"
       << "  float* input = s->input;\n"
       << "  float logits[" << m_.classes.size() << "];\n"
       << "  int f, i;\n";
    read_rows("  ");
    if (m_.has_conv) {
      const nn::Conv1dSpec& c = m_.conv.spec;
      const int t = c.out_steps(), ch = c.out_channels;
      o_ << "  {\n"
         << "    /* pooled per channel over time: the mean, the maximum, the mean of the newest " << m_.recent << " steps */\n"
         << "    float* conv = s->conv;\n"
         << "    float pooled[" << 3 * ch << "];\n"
         << "    int k, step;\n"
         << "    " << n_ << "_conv(" << n_ << "_conv_w, " << n_ << "_conv_b, " << c.channels << ", " << ch << ", " << c.kernel
         << ", " << c.stride << ", " << t << ", input, conv);\n"
         << "    " << n_ << "_activate(conv, " << t * ch << ", " << activation_code(m_.conv.activation) << ");\n"
         << "    for (k = 0; k < " << ch << "; ++k) {\n"
         << "      float sum = 0.0f, top = conv[k], recent = 0.0f;\n"
         << "      for (step = 0; step < " << t << "; ++step) {\n"
         << "        const float v = conv[step * " << ch << " + k];\n"
         << "        sum += v;\n"
         << "        if (v > top) top = v;\n"
         << "      }\n"
         << "      for (step = " << t - m_.recent << "; step < " << t << "; ++step) recent += conv[step * " << ch << " + k];\n"
         << "      pooled[k] = sum / " << t << ".0f;\n"
         << "      pooled[" << ch << " + k] = top;\n"
         << "      pooled[" << 2 * ch << " + k] = recent / " << m_.recent << ".0f;\n"
         << "    }\n"
         << "    " << n_ << "_net(pooled, logits);\n"
         << "  }\n";
    } else {
      o_ << "  " << n_ << "_net(input, logits);\n";
    }
    o_ << "  " << n_ << "_softmax(logits, probs, " << m_.classes.size() << ");\n"
       << "  (void)i;\n"
       << "  return s->seen == " << upper_ << "_WINDOW;\n"
       << "}\n";
  }

  void joint_targets() {
    array(n_ + "_target_scale", m_.target_scale.data(), m_.target_scale.size());
    array(n_ + "_target_offset", m_.target_offset.data(), m_.target_offset.size());
    o_ << "\n/* The simulator's targets: clip to +-" << c_float(m_.action_clip)
       << ", then offset + scale x action (legs: rad, wheels: rad/s). */\n"
       << "void " << n_ << "_joint_targets(const float* action, float* target) {\n"
       << "  int k;\n"
       << "  for (k = 0; k < " << upper_ << "_ACTION_SIZE; ++k) {\n"
       << "    const float a = action[k] < -" << c_float(m_.action_clip) << " ? -" << c_float(m_.action_clip)
       << " : (action[k] > " << c_float(m_.action_clip) << " ? " << c_float(m_.action_clip) << " : action[k]);\n"
       << "    target[k] = " << n_ << "_target_scale[k] * a + " << n_ << "_target_offset[k];\n"
       << "  }\n"
       << "}\n";
  }

  const Model& m_;
  std::string n_, upper_;
  std::ostringstream o_;
};

}  // namespace

std::string c_identifier(const std::string& stem) {
  std::string id;
  for (char c : stem) id += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0]))) id = "model_" + id;
  return id;
}

std::string c_float(float v) {
  std::string s = number_text(static_cast<double>(v), 9);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

std::string c_source(const Model& m, const std::string& name, const std::string& producer) {
  return CWriter(m, name).text(producer);
}

}  // namespace wh::exporter
