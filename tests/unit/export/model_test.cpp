// The exported model (lib/export/model) of each shipped kind, evaluated here by hand from its plain arrays, acts
// as the controller it came from: a policy, the student over its history, the gate and its experts, the selector.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "control/gate.hpp"
#include "control/policy.hpp"
#include "core/rng.hpp"
#include "export/model.hpp"
#include "moe/gate.hpp"
#include "robot/wheely.hpp"
#include "selector/selector.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::exporter;

namespace {

using Vec = std::vector<float>;

using wh::test::shipped;

float activate(float v, nn::Activation a) {
  switch (a) {
    case nn::Activation::elu: return v > 0 ? v : std::expm1(v);
    case nn::Activation::relu: return v > 0 ? v : 0;
    case nn::Activation::tanh: return std::tanh(v);
  }
  return v;
}

Vec normalize(const Normalization& n, const float* x, int size) {
  Vec y(x, x + size);
  if (!n.applied) return y;
  for (int i = 0; i < size; ++i) y[i] = std::clamp((x[i] - n.shift[i]) * n.scale[i], -n.clip, n.clip);
  return y;
}

Vec dense(const Dense& d, Vec x) {
  for (size_t l = 0; l < d.layers(); ++l) {
    const int in = d.layer_inputs(l), out = d.layer_outputs(l);
    Vec y(static_cast<size_t>(out));
    for (int o = 0; o < out; ++o) {
      double acc = d.params[d.bias_offset(l) + o];
      for (int i = 0; i < in; ++i) acc += d.params[d.weight_offset(l) + static_cast<size_t>(i) * out + o] * x[i];
      y[o] = l + 1 < d.layers() ? activate(static_cast<float>(acc), d.spec.activation) : static_cast<float>(acc);
    }
    x = y;
  }
  return x;
}

// Time-major output of the convolution over time-major rows, activated.
Vec convolve(const Convolution& c, const Vec& x) {
  const nn::Conv1dSpec& s = c.spec;
  const size_t weights = c.params.size() - s.out_channels;
  Vec y;
  for (int t = 0; t < s.out_steps(); ++t)
    for (int oc = 0; oc < s.out_channels; ++oc) {
      double acc = c.params[weights + oc];
      for (int p = 0; p < s.kernel * s.channels; ++p)
        acc += c.params[oc + static_cast<size_t>(s.out_channels) * p] * x[static_cast<size_t>(t) * s.stride * s.channels + p];
      y.push_back(activate(static_cast<float>(acc), c.activation));
    }
  return y;
}

Vec softmax(Vec z) {
  const float top = *std::max_element(z.begin(), z.end());
  double sum = 0;
  for (float& v : z) sum += (v = std::exp(v - top));
  for (float& v : z) v = static_cast<float>(v / sum);
  return z;
}

// The model's output for a window of history + 1 raw observations (oldest first).
Vec evaluate(const Model& m, const std::vector<Vec>& window) {
  Vec rows;
  for (int r : m.rows) {
    const Vec n = normalize(m.norm, window[static_cast<size_t>(r)].data(), m.obs_size);
    rows.insert(rows.end(), n.begin(), n.end());
  }
  switch (m.kind) {
    case ModelKind::policy: return dense(m.net, rows);
    case ModelKind::student: {
      Vec head(rows.begin(), rows.begin() + m.obs_size);
      const Vec f = convolve(m.conv, rows);
      head.insert(head.end(), f.begin(), f.end());
      return dense(m.net, head);
    }
    case ModelKind::gate: {
      const Vec w = softmax(dense(m.net, rows));
      Vec action(static_cast<size_t>(m.action_size()), 0.f);
      for (size_t e = 0; e < m.experts.size(); ++e) {
        const Vec mean = dense(m.experts[e].net, normalize(m.experts[e].norm, window.back().data(), m.obs_size));
        for (size_t i = 0; i < action.size(); ++i) action[i] += w[e] * mean[i];
      }
      return action;
    }
    case ModelKind::selector: {
      if (!m.has_conv) return softmax(dense(m.net, rows));
      const Vec a = convolve(m.conv, rows);
      const int t = m.conv.spec.out_steps(), c = m.conv.spec.out_channels;
      Vec pooled(static_cast<size_t>(3 * c), 0.f);
      for (int k = 0; k < c; ++k) {
        double sum = 0, recent = 0;
        float top = a[k];
        for (int s = 0; s < t; ++s) {
          sum += a[static_cast<size_t>(s) * c + k];
          top = std::max(top, a[static_cast<size_t>(s) * c + k]);
          if (s >= t - m.recent) recent += a[static_cast<size_t>(s) * c + k];
        }
        pooled[k] = static_cast<float>(sum / t);
        pooled[c + k] = top;
        pooled[2 * c + k] = static_cast<float>(recent / m.recent);
      }
      return softmax(dense(m.net, pooled));
    }
  }
  return {};
}

// Observations of a robot that moves a little each step (so the history's rows differ).
std::vector<Vec> observations(int steps) {
  Rng rng(7);
  std::vector<Vec> out;
  Vec obs(task::kObsSize);
  for (float& v : obs) v = static_cast<float>(rng.normal());
  for (int s = 0; s < steps; ++s) {
    for (float& v : obs) v += static_cast<float>(0.2 * rng.normal());
    out.push_back(obs);
  }
  return out;
}

// The window the caller keeps at step s: the episode's first observation before its start.
std::vector<Vec> window_at(const std::vector<Vec>& obs, int s, int history) {
  std::vector<Vec> w;
  for (int r = s - history; r <= s; ++r) w.push_back(obs[static_cast<size_t>(std::max(0, r))]);
  return w;
}

void expect_near(const Vec& got, const float* want, size_t n, const std::string& where) {
  ASSERT_EQ(got.size(), n) << where;
  for (size_t i = 0; i < n; ++i) EXPECT_NEAR(got[i], want[i], 1e-5 * std::max(1.f, std::abs(want[i]))) << where << " " << i;
}

}  // namespace

TEST(ExportModel, APolicysModelActsAsThePolicy) {
  auto policy = control::read_policy(shipped("flat.policy"));
  const Model m = from_policy(*policy);
  EXPECT_EQ(m.kind, ModelKind::policy);
  EXPECT_EQ(m.history, 0);
  EXPECT_EQ(m.rows, std::vector<int>{0});
  control::PolicyController c(policy);
  std::array<float, task::kActionSize> action{};
  for (const Vec& obs : observations(10)) {
    c.act(obs.data(), 0, action.data());
    expect_near(evaluate(m, {obs}), action.data(), action.size(), "flat");
  }
  // The joint targets' offset is the default pose for the legs, 0 for the wheels; their scale the file's.
  const auto& pose = robot::wheely_default_pose();
  for (int k = 0; k < task::kActionSize; ++k) {
    EXPECT_EQ(m.joint_names[k], robot::wheely_joint_names()[k]);
    EXPECT_EQ(m.velocity_control[k], k >= task::kLegJoints);  // the wheels take velocity targets
    EXPECT_EQ(m.target_offset[k], m.velocity_control[k] ? 0.f : static_cast<float>(pose[k]));
    EXPECT_EQ(m.target_scale[k], static_cast<float>(m.velocity_control[k] ? policy->setup.sim.wheel_action_scale
                                                                          : policy->setup.sim.leg_action_scale));
  }
}

TEST(ExportModel, AStudentsModelReadsTheCallersHistoryAsTheStudentReadsItsOwn) {
  auto policy = control::read_policy(shipped("student.policy"));
  const Model m = from_policy(*policy);
  ASSERT_EQ(m.kind, ModelKind::student);
  ASSERT_EQ(m.history, policy->history.frames * policy->history.stride);
  ASSERT_EQ(m.rows.front(), m.history);  // the current observation first, then one every stride steps back
  ASSERT_EQ(m.rows.back(), 0);
  control::PolicyController c(policy);
  std::array<float, task::kActionSize> action{};
  const std::vector<Vec> obs = observations(3 * m.history);
  for (int s = 0; s < static_cast<int>(obs.size()); ++s) {
    c.act(obs[static_cast<size_t>(s)].data(), 0, action.data());
    expect_near(evaluate(m, window_at(obs, s, m.history)), action.data(), action.size(), "student step " + std::to_string(s));
  }
}

TEST(ExportModel, AGatesModelMixesItsExpertsAsTheGateDoes) {
  auto gate = control::read_gate(shipped("gate.gate"));
  const Model m = from_gate(*gate);
  ASSERT_EQ(m.kind, ModelKind::gate);
  ASSERT_EQ(m.experts.size(), gate->experts.size());
  EXPECT_EQ(m.classes.front(), "flat");
  moe::GateController c(gate, {});
  std::array<float, task::kActionSize> action{};
  const std::vector<Vec> obs = observations(2 * m.history + 3);
  for (int s = 0; s < static_cast<int>(obs.size()); ++s) {
    c.act(obs[static_cast<size_t>(s)].data(), 0, action.data());
    expect_near(evaluate(m, window_at(obs, s, m.history)), action.data(), action.size(), "gate step " + std::to_string(s));
  }
}

TEST(ExportModel, ASelectorsModelClassifiesAWindowAsTheSelectorDoes) {
  auto sel = selector::read_selector(shipped("terrain.selector"));
  const Model m = from_selector(*sel);
  ASSERT_EQ(m.kind, ModelKind::selector);
  ASSERT_EQ(m.history + 1, sel->shape.steps);
  ASSERT_EQ(static_cast<int>(m.rows.size()), sel->shape.rows());
  EXPECT_EQ(m.rows.back(), m.history);  // the newest row is read
  selector::Classifier c(sel);
  const std::vector<Vec> obs = observations(sel->shape.steps + 12);
  for (int s : {sel->shape.steps - 1, sel->shape.steps + 11}) {
    const std::vector<Vec> w = window_at(obs, s, m.history);
    Vec flat;
    for (const Vec& r : w) flat.insert(flat.end(), r.begin(), r.end());
    const float* p = c.classify(flat.data());
    expect_near(evaluate(m, w), p, sel->classes.size(), "selector");
  }
}
