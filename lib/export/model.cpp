// The exported model of a policy, a student, a gate or a selector, read off the loaded files.
#include "export/model.hpp"

#include <algorithm>

#include "robot/wheely.hpp"
#include "task/observation.hpp"

namespace wh::exporter {

namespace {

// The float32 shift and scale nn::RunningNormalizer applies, when it is applied.
Normalization normalization(bool applied, const nn::RunningNormalizer& n) {
  Normalization out;
  out.applied = applied;
  if (!applied) return out;
  out.shift.assign(n.shift().data(), n.shift().data() + n.shift().size());
  out.scale.assign(n.scale().data(), n.scale().data() + n.scale().size());
  out.clip = static_cast<float>(n.config().clip);
  return out;
}

// The joints, their targets' scale and offset and the control period of a controller's setup.
void put_actuation(const control::Setup& setup, Model& m) {
  const robot::JointMap map = robot::joint_map(*setup.model);
  m.action_clip = static_cast<float>(setup.sim.action_clip);
  m.control_dt = setup.sim.control_dt();
  for (size_t k = 0; k < map.size(); ++k) {
    const bool velocity = map.velocity_control[k];
    m.joint_names.push_back(map.names[k]);
    m.velocity_control.push_back(velocity);
    m.target_scale.push_back(static_cast<float>(velocity ? setup.sim.wheel_action_scale : setup.sim.leg_action_scale));
    m.target_offset.push_back(static_cast<float>(velocity ? 0.0 : map.default_pos[k]));
  }
}

// The rows control::FrameHistory gives a network: the current observation, then one every `stride` steps back.
std::vector<int> frame_rows(const control::FrameLayout& layout) {
  std::vector<int> rows;
  const int current = layout.frames * layout.stride;
  for (int f = 0; f <= layout.frames; ++f) rows.push_back(current - f * layout.stride);
  return rows;
}

}  // namespace

std::string kind_name(ModelKind k) {
  switch (k) {
    case ModelKind::policy: return "policy";
    case ModelKind::student: return "student";
    case ModelKind::gate: return "gate";
    case ModelKind::selector: return "selector";
  }
  return "policy";
}

int Dense::layer_inputs(size_t l) const { return l == 0 ? spec.inputs : spec.hidden[l - 1]; }

int Dense::layer_outputs(size_t l) const { return l == spec.hidden.size() ? spec.outputs : spec.hidden[l]; }

size_t Dense::weight_offset(size_t l) const {
  size_t offset = 0;
  for (size_t i = 0; i < l; ++i)
    offset += static_cast<size_t>(layer_inputs(i) + 1) * static_cast<size_t>(layer_outputs(i));
  return offset;
}

Model from_policy(const control::Policy& p) {
  Model m;
  m.source = p.path;
  m.obs_size = task::kObsSize;
  m.norm = normalization(p.normalize_obs, p.normalizer);
  m.net.spec = p.actor_spec;
  m.net.params = p.actor_params;
  if (p.student) {
    m.kind = ModelKind::student;
    m.history = p.history.frames * p.history.stride;
    m.rows = frame_rows(p.history);
    m.has_conv = true;
    m.conv.spec = p.student_spec.conv_spec();
    m.conv.activation = p.student_spec.activation;
    const size_t conv_count = m.conv.spec.param_count();
    m.conv.params.assign(p.student_params.begin(), p.student_params.begin() + static_cast<std::ptrdiff_t>(conv_count));
  } else {
    m.kind = ModelKind::policy;
    m.rows = {0};
  }
  put_actuation(p.setup, m);
  return m;
}

Model from_gate(const control::Gate& g) {
  Model m;
  m.kind = ModelKind::gate;
  m.source = g.path;
  m.obs_size = task::kObsSize;
  m.history = g.layout.frames * g.layout.stride;
  m.rows = frame_rows(g.layout.history());
  m.norm = normalization(g.normalize_obs, g.normalizer);
  m.net.spec = g.actor_spec;
  m.net.params = g.actor_params;
  for (const control::GateExpert& e : g.experts) {
    ExpertNet x;
    x.kind = terrain::kind_name(e.kind);
    x.norm = normalization(e.policy->normalize_obs, e.policy->normalizer);
    x.net.spec = e.policy->actor_spec;
    x.net.params = e.policy->actor_params;
    m.classes.push_back(x.kind);
    m.experts.push_back(std::move(x));
  }
  put_actuation(g.setup, m);
  return m;
}

Model from_selector(const selector::Selector& s) {
  Model m;
  m.kind = ModelKind::selector;
  m.source = s.path;
  m.obs_size = s.obs_size();
  m.history = s.shape.steps - 1;
  for (int r = 0; r < s.shape.rows(); ++r) m.rows.push_back(s.shape.first() + r * s.shape.every);
  m.norm = normalization(true, s.normalizer);
  m.classes = s.classes;
  m.control_dt = s.control_dt;
  const selector::NetSpec& spec = s.net->spec();
  const float* params = s.net->params();
  size_t conv_count = 0;
  if (spec.arch == selector::Arch::conv) {
    m.has_conv = true;
    m.conv.spec = {spec.channels, spec.rows, spec.conv_channels, spec.kernel, spec.stride};
    m.conv.activation = nn::Activation::elu;  // the selector's convolution is always followed by an ELU
    conv_count = m.conv.spec.param_count();
    m.conv.params.assign(params, params + conv_count);
    m.recent = std::max(1, m.conv.spec.out_steps() / 4);
    m.net.spec = {3 * spec.conv_channels, spec.hidden, spec.classes, spec.activation};
  } else {
    m.net.spec = {spec.rows * spec.channels, spec.hidden, spec.classes, spec.activation};
  }
  m.net.params.assign(params + conv_count, params + s.net->param_count());
  return m;
}

}  // namespace wh::exporter
