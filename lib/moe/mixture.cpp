// The mixture of experts: the selector names the kind every selection step, the margin and dwell decide the switch.
#include "moe/mixture.hpp"

#include <algorithm>
#include <cmath>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "task/observation.hpp"
#include "task/settings.hpp"

namespace wh::moe {

namespace {

control::Setup mixture_setup(const std::vector<Expert>& experts, int default_expert, bool oracle) {
  control::Setup s = experts[static_cast<size_t>(default_expert)].policy->setup;
  s.name = oracle ? "oracle" : "moe";
  return s;
}

int find_default(const std::vector<Expert>& experts, const std::string& name) {
  const terrain::Kind k = terrain::parse_kind(name);
  for (size_t i = 0; i < experts.size(); ++i)
    if (experts[i].kind == k) return static_cast<int>(i);
  throw BadValue("default-expert", name, "no " + BadValue::ref("expert") + " " + name + "=POLICY was given");
}

}  // namespace

MixtureController::MixtureController(std::shared_ptr<const selector::Selector> sel, std::vector<Expert> experts,
                                     MixtureOptions o)
    : Controller(mixture_setup(experts.empty() ? throw BadValue("expert", "expected at least one KIND=POLICY")
                                               : experts,
                               find_default(experts, o.default_expert), o.oracle)),
      selector_(std::move(sel)), experts_(std::move(experts)), o_(std::move(o)) {
  default_ = find_default(experts_, o_.default_expert);
  for (size_t i = 0; i < experts_.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (experts_[i].kind == experts_[j].kind)
        throw BadValue("expert", terrain::kind_name(experts_[i].kind), "given twice");
  const control::Policy& base = *experts_[static_cast<size_t>(default_)].policy;
  const task::ObsLayout base_layout = task::observation_layout(base.setup.task);
  for (const Expert& e : experts_) control::check_same_setup(*e.policy, base, "the default expert");
  const double dt = base.setup.sim.control_dt();
  if (!(o_.select_every > 0) || !std::isfinite(o_.select_every))
    throw BadValue("select-every", "expected a positive number of seconds");
  if (!(o_.min_dwell >= 0) || !std::isfinite(o_.min_dwell)) throw BadValue("min-dwell", "expected 0 or more seconds");
  if (!(o_.margin >= 0 && o_.margin < 1)) throw BadValue("margin", "expected a fraction in [0, 1)");
  if (!(o_.confidence >= 0 && o_.confidence <= 1)) throw BadValue("confidence", "expected a probability in [0, 1]");
  if (!(o_.blend >= 0) || !std::isfinite(o_.blend)) throw BadValue("blend", "expected 0 or more seconds");
  if (!(o_.smooth >= 0) || !std::isfinite(o_.smooth)) throw BadValue("smooth", "expected 0 or more seconds");
  // Spans of at most the longest episode: each then converts to a whole number of control steps without overflow.
  for (const auto& [key, span] : {std::pair<const char*, double>{"select-every", o_.select_every},
                                  {"min-dwell", o_.min_dwell}, {"blend", o_.blend}, {"smooth", o_.smooth}})
    if (span > kMaxEpisodeSeconds)
      throw BadValue(key, "expected at most " + std::to_string(static_cast<int>(kMaxEpisodeSeconds)) +
                              " seconds (the longest episode)");
  select_steps_ = std::max<long long>(1, std::llround(o_.select_every / dt));
  dwell_steps_ = std::llround(o_.min_dwell / dt);
  blend_steps_ = std::llround(o_.blend / dt);
  if (o_.smooth > 0) smooth_keep_ = static_cast<float>(std::exp(-static_cast<double>(select_steps_) * dt / o_.smooth));
  if (!o_.oracle) {
    if (!selector_) throw BadValue("selector", "expected FILE (or " + BadValue::ref("oracle") + ")");
    const selector::Selector& s = *selector_;
    if (std::abs(s.control_dt - dt) > 1e-12)
      throw Error(s.path + ": the selector was fitted on histories at " + std::to_string(s.control_dt) +
                  " s a step, the experts run at " + std::to_string(dt) + " s");
    if (!s.robot.empty() && s.robot != base.setup.model->name)
      throw Error(s.path + ": the selector was fitted on robot '" + s.robot + "', the experts drive '" +
                  base.setup.model->name + "'");
    if (const std::string d = task::layout_difference(base_layout, s.layout); !d.empty())
      throw Error(base.path + ": the expert was trained with other observations than selector " + s.path +
                  " expects: " + d);
    for (size_t c = 0; c < s.classes.size(); ++c) {
      const int e = expert_of(s.kinds[c]);
      if (e < 0)
        throw Error(s.path + ": selector class '" + s.classes[c] + "' has no expert: give --expert " +
                    terrain::kind_name(s.kinds[c]) + "=POLICY");
      class_expert_.push_back(e);
    }
  }
  for (const Expert& e : experts_) policies_.push_back(std::make_unique<control::PolicyController>(e.policy));
  if (selector_ && !o_.oracle) {
    classifier_ = std::make_unique<selector::Classifier>(selector_);
    history_ = control::ObsHistory(selector_->shape.steps, selector_->obs_size());
    probs_.assign(selector_->classes.size(), 0.f);
    smoothed_.assign(selector_->classes.size(), 0.f);
  }
  expert_steps_.assign(experts_.size(), 0);
  old_action_.assign(task::kActionSize, 0.f);
  reset();
}

MixtureController::MixtureController(const MixtureController& other)
    : Controller(other), selector_(other.selector_), experts_(other.experts_), o_(other.o_), default_(other.default_),
      class_expert_(other.class_expert_), select_steps_(other.select_steps_), dwell_steps_(other.dwell_steps_),
      blend_steps_(other.blend_steps_), smooth_keep_(other.smooth_keep_), history_(other.history_),
      probs_(other.probs_), smoothed_(other.smoothed_), old_action_(other.old_action_),
      expert_steps_(other.expert_steps_) {
  for (const Expert& e : experts_) policies_.push_back(std::make_unique<control::PolicyController>(e.policy));
  if (other.classifier_) classifier_ = std::make_unique<selector::Classifier>(selector_);
  reset();
}

std::unique_ptr<control::Controller> MixtureController::clone() const {
  return std::unique_ptr<control::Controller>(new MixtureController(*this));
}

int MixtureController::expert_of(terrain::Kind k) const {
  for (size_t i = 0; i < experts_.size(); ++i)
    if (experts_[i].kind == k) return static_cast<int>(i);
  return -1;
}

io::Map MixtureController::describe() const {
  std::vector<io::Map> experts;
  for (const Expert& e : experts_) {
    io::Map m;
    m.put("kind", terrain::kind_name(e.kind)).put("path", e.policy->path).put("trained_on", e.policy->trained_on);
    experts.push_back(m);
  }
  io::Map m;
  m.put("kind", o_.oracle ? "oracle" : "moe").put("experts", experts);
  m.put("default_expert", terrain::kind_name(experts_[static_cast<size_t>(default_)].kind));
  if (selector_ && !o_.oracle) {
    m.put("selector", selector_->path).put("classes", selector_->classes);
    m.put("window_s", selector_->window_s()).put("rate_s", selector_->rate_s());
  }
  m.put("select_every", o_.select_every).put("select_steps", select_steps_);
  m.put("min_dwell", o_.min_dwell).put("margin", o_.margin).put("confidence", o_.confidence);
  m.put("blend", o_.blend).put("blend_steps", blend_steps_);
  if (o_.smooth > 0) m.put("smooth", o_.smooth);
  return m;
}

void MixtureController::reset() {
  for (auto& p : policies_) p->reset();
  history_.clear();
  std::fill(probs_.begin(), probs_.end(), 0.f);
  std::fill(smoothed_.begin(), smoothed_.end(), 0.f);
  std::fill(expert_steps_.begin(), expert_steps_.end(), 0);
  acting_ = default_;
  best_class_ = -1;
  blend_from_ = -1;
  blend_weight_ = 1.f;
  steps_ = held_ = switches_ = selections_ = 0;
  first_selection_t_ = -1;
}

void MixtureController::act(const float* obs, double t, float* action) {
  int want = acting_;
  if (o_.oracle) {
    // The true kind's expert at once; on a kind without an expert the acting one goes on.
    if (const int e = expert_of(ground_); e >= 0) want = e;
  } else {
    history_.push(obs);
    if (history_.full() && (history_.count() - history_.steps()) % select_steps_ == 0) {
      const float* p = classifier_->classify(history_.window());
      std::copy(p, p + probs_.size(), probs_.begin());
      // The hand-over reads the answer itself, or the running average that starts at the first answer.
      if (o_.smooth > 0)
        for (size_t c = 0; c < probs_.size(); ++c)
          smoothed_[c] = selections_ == 0 ? probs_[c] : smooth_keep_ * smoothed_[c] + (1.f - smooth_keep_) * probs_[c];
      const std::vector<float>& read = o_.smooth > 0 ? smoothed_ : probs_;
      best_class_ = static_cast<int>(std::max_element(read.begin(), read.end()) - read.begin());
      if (selections_++ == 0) first_selection_t_ = t;
      // Unsure: the default expert (a robust all-rounder, when so chosen) rather than a guess's specialist, with no
      // margin to pass; sure: the most probable kind's, when it leads the acting kind by the margin.
      const float best_p = read[static_cast<size_t>(best_class_)];
      const bool unsure = best_p < static_cast<float>(o_.confidence);
      const int candidate = unsure ? default_ : class_expert_[static_cast<size_t>(best_class_)];
      const int acting_class = selector_->class_of(experts_[static_cast<size_t>(acting_)].kind);
      const float acting_p = acting_class >= 0 ? read[static_cast<size_t>(acting_class)] : 0.f;
      const bool leads = unsure || best_p - acting_p >= static_cast<float>(o_.margin);
      if (candidate != acting_ && held_ >= dwell_steps_ && leads) want = candidate;
    }
  }
  if (want != acting_) {
    // A switch during a blend blends from the expert that was acting, not from the mix.
    blend_from_ = blend_steps_ > 0 ? acting_ : -1;
    acting_ = want;
    held_ = 0;
    ++switches_;
  }
  policies_[static_cast<size_t>(acting_)]->act(obs, t, action);
  blend_weight_ = 1.f;
  if (blend_from_ >= 0 && held_ < blend_steps_) {
    // The new expert's share rises by 1 / (blend steps + 1) a step: 1 / (n + 1) at the switch, whole n steps on.
    blend_weight_ = static_cast<float>(held_ + 1) / static_cast<float>(blend_steps_ + 1);
    policies_[static_cast<size_t>(blend_from_)]->act(obs, t, old_action_.data());
    for (int k = 0; k < task::kActionSize; ++k)
      action[k] = blend_weight_ * action[k] + (1.f - blend_weight_) * old_action_[static_cast<size_t>(k)];
  } else {
    blend_from_ = -1;
  }
  ++held_;
  ++steps_;
  ++expert_steps_[static_cast<size_t>(acting_)];
}

void MixtureController::annotate_step(io::Map& r) const {
  r.put("expert", terrain::kind_name(experts_[static_cast<size_t>(acting_)].kind));
  if (best_class_ >= 0) {
    r.put("selected", selector_->classes[static_cast<size_t>(best_class_)]);
    r.put("probs", probs_);
    if (o_.smooth > 0) r.put("smoothed", smoothed_);
  }
  if (blend_from_ >= 0)
    r.put("blend_from", terrain::kind_name(experts_[static_cast<size_t>(blend_from_)].kind))
        .put("blend_weight", blend_weight_);
}

void MixtureController::annotate_episode(io::Map& r) const {
  io::Map steps;
  for (size_t i = 0; i < experts_.size(); ++i) steps.put(terrain::kind_name(experts_[i].kind), expert_steps_[i]);
  r.put("switches", switches_).put("selections", selections_).put("first_selection_t", first_selection_t_);
  r.put("expert_steps", steps);
}

}  // namespace wh::moe
