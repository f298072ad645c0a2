// The mixture of experts (lib/moe/mixture): expert specs, the oracle switching to the true kind's expert at once
// (and acting exactly as that expert), the records it annotates, and the checks on its experts and options.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "app/cli.hpp"
#include "control/policy.hpp"
#include "core/error.hpp"
#include "io/bad_value.hpp"
#include "io/record.hpp"
#include "moe/mixture.hpp"
#include "selector/selector.hpp"
#include "task/observation.hpp"
#include "terrain/terrain.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::moe;

namespace {

std::shared_ptr<const control::Policy> shipped_expert(const std::string& kind) {
  return control::read_policy(app::share_path("policies/" + kind + ".policy"));
}

Expert expert(const std::string& kind) { return {terrain::parse_kind(kind), shipped_expert(kind)}; }

// The seven shipped experts, in the kinds' order.
std::vector<Expert> seven_experts() {
  std::vector<Expert> experts;
  for (const terrain::Kind& k : terrain::all_kinds()) experts.push_back(expert(terrain::kind_name(k)));
  return experts;
}

// A constant blind observation of a robot standing level (gravity straight down), the rest a fixed pattern.
std::array<float, task::kObsSize> level_observation() {
  std::array<float, task::kObsSize> obs{};
  for (int i = 0; i < task::kObsSize; ++i) obs[static_cast<size_t>(i)] = 0.02f * static_cast<float>(i % 5);
  obs[5] = -1.f;
  return obs;
}

MixtureOptions oracle() {
  MixtureOptions o;
  o.oracle = true;
  return o;
}

// What the mixture wrote into a step record.
std::string acting_expert(const MixtureController& m) {
  io::Map r;
  m.annotate_step(r);
  const std::string bytes = r.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  return io::Fields(oh.get(), "step").string("expert");
}

// The key of the setting fn refuses (a wh::BadValue), or "" when it throws no BadValue.
template <typename Fn>
std::string bad_value_key(Fn fn) {
  try {
    fn();
  } catch (const BadValue& e) {
    return e.key;
  } catch (const std::exception&) {
  }
  return "";
}

}  // namespace

TEST(MoeMixture, ExpertSpecsAreKindEqualsFile) {
  const auto [kind, file] = parse_expert_spec("stairs-up=a/b=c.policy");
  EXPECT_EQ(kind, terrain::parse_kind("stairs-up"));
  EXPECT_EQ(file, "a/b=c.policy");
  for (const char* bad : {"stairs-up", "=x.policy", "flat="}) {
    EXPECT_EQ(test::error_of<std::exception>([&] { parse_expert_spec(bad); }),
              std::string("expert '") + bad + "': expected KIND=POLICY, e.g. stairs-up=stairs-up.policy");
    EXPECT_EQ(bad_value_key([&] { parse_expert_spec(bad); }), "expert") << bad;
  }
  EXPECT_THROW(parse_expert_spec("stairs=x.policy"), UsageError);
}

TEST(MoeMixture, OracleSwitchesToTheTrueKindsExpertAndActsAsIt) {
  MixtureController m(nullptr, {expert("flat"), expert("stairs-up")}, oracle());
  EXPECT_EQ(m.name(), "oracle");
  control::PolicyController flat(shipped_expert("flat")), stairs(shipped_expert("stairs-up"));
  std::array<float, task::kObsSize> obs{};
  for (int i = 0; i < task::kObsSize; ++i) obs[static_cast<size_t>(i)] = 0.01f * static_cast<float>(i % 7);
  std::array<float, task::kActionSize> got{}, want{};
  m.see_ground(terrain::parse_kind("flat"));
  m.act(obs.data(), 0.0, got.data());
  flat.act(obs.data(), 0.0, want.data());
  EXPECT_EQ(acting_expert(m), "flat");
  EXPECT_EQ(got, want);
  m.see_ground(terrain::parse_kind("stairs-up"));
  m.act(obs.data(), 0.02, got.data());
  stairs.act(obs.data(), 0.02, want.data());
  EXPECT_EQ(acting_expert(m), "stairs-up");  // at once: the oracle knows
  EXPECT_EQ(got, want);
  // A kind without an expert leaves the acting one on.
  m.see_ground(terrain::parse_kind("slope-up"));
  m.act(obs.data(), 0.04, got.data());
  EXPECT_EQ(acting_expert(m), "stairs-up");
  io::Map ep;
  m.annotate_episode(ep);
  const std::string bytes = ep.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  const io::Fields f(oh.get(), "episode");
  EXPECT_EQ(f.integer("switches"), 1);
  EXPECT_EQ(f.integer("selections"), 0);
  EXPECT_EQ(f.map("expert_steps").integer("flat"), 1);
  EXPECT_EQ(f.map("expert_steps").integer("stairs-up"), 2);
  // reset starts the next episode on the default expert.
  m.reset();
  EXPECT_EQ(acting_expert(m), "flat");
}

TEST(MoeMixture, ABlendHandsTheActionOverLinearly) {
  // Two control steps of blend: at the switch the new expert gives a third of the action, then two thirds, then all.
  MixtureOptions o = oracle();
  o.blend = 0.04;
  MixtureController m(nullptr, {expert("flat"), expert("stairs-up")}, o);
  control::PolicyController flat(shipped_expert("flat")), stairs(shipped_expert("stairs-up"));
  ASSERT_NEAR(flat.policy().setup.sim.control_dt(), 0.02, 1e-12);
  std::array<float, task::kObsSize> obs{};
  for (int i = 0; i < task::kObsSize; ++i) obs[static_cast<size_t>(i)] = 0.01f * static_cast<float>(i % 7);
  std::array<float, task::kActionSize> got{}, a_flat{}, a_stairs{};
  flat.act(obs.data(), 0.0, a_flat.data());
  stairs.act(obs.data(), 0.0, a_stairs.data());
  auto step_fields = [&] {
    io::Map r;
    m.annotate_step(r);
    return r.bytes();
  };
  m.see_ground(terrain::parse_kind("flat"));
  m.act(obs.data(), 0.0, got.data());
  EXPECT_EQ(got, a_flat);
  EXPECT_EQ(step_fields().find("blend_from"), std::string::npos);
  m.see_ground(terrain::parse_kind("stairs-up"));
  for (int i = 1; i <= 3; ++i) {
    m.act(obs.data(), 0.02 * i, got.data());
    const float w = std::min(1.f, static_cast<float>(i) / 3.f);
    for (int k = 0; k < task::kActionSize; ++k)
      EXPECT_NEAR(got[static_cast<size_t>(k)],
                  w * a_stairs[static_cast<size_t>(k)] + (1 - w) * a_flat[static_cast<size_t>(k)], 1e-6f)
          << "step " << i << " action " << k;
    const std::string bytes = step_fields();
    msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
    const io::Fields f(oh.get(), "step");
    EXPECT_EQ(f.string("expert"), "stairs-up");
    if (i < 3) {
      EXPECT_EQ(f.string("blend_from"), "flat");
      EXPECT_NEAR(f.number("blend_weight"), w, 1e-6);
    } else {
      EXPECT_EQ(bytes.find("blend_from"), std::string::npos);  // handed over: the new expert alone
    }
  }
  EXPECT_EQ(got, a_stairs);
  o.blend = -0.1;
  EXPECT_EQ(test::error_of<std::exception>([&] { MixtureController(nullptr, {expert("flat")}, o); }),
            "blend: expected 0 or more seconds");
  EXPECT_EQ(bad_value_key([&] { MixtureController(nullptr, {expert("flat")}, o); }), "blend");
}

TEST(MoeMixture, ExpertsAndOptionsAreChecked) {
  // No experts at all is a usage error (which of its two messages comes first depends on the order the compiler
  // evaluates the base initialiser's arguments in: GCC names the missing default expert).
  EXPECT_THROW(MixtureController(nullptr, {}, oracle()), UsageError);
  EXPECT_EQ(test::error_of<std::exception>([] { MixtureController(nullptr, {expert("stairs-up")}, oracle()); }),
            "default-expert 'flat': no expert flat=POLICY was given");
  EXPECT_EQ(bad_value_key([] { MixtureController(nullptr, {expert("stairs-up")}, oracle()); }), "default-expert");
  EXPECT_EQ(
      test::error_of<std::exception>([] { MixtureController(nullptr, {expert("flat"), expert("flat")}, oracle()); }),
      "expert 'flat': given twice");
  EXPECT_EQ(bad_value_key([] { MixtureController(nullptr, {expert("flat"), expert("flat")}, oracle()); }), "expert");
  EXPECT_EQ(test::error_of<std::exception>([] { MixtureController(nullptr, {expert("flat")}, MixtureOptions{}); }),
            "selector: expected FILE (or oracle)");
  EXPECT_EQ(bad_value_key([] { MixtureController(nullptr, {expert("flat")}, MixtureOptions{}); }), "selector");
  MixtureOptions o = oracle();
  o.margin = 1;
  EXPECT_EQ(test::error_of<std::exception>([&] { MixtureController(nullptr, {expert("flat")}, o); }),
            "margin: expected a fraction in [0, 1)");
  EXPECT_EQ(bad_value_key([&] { MixtureController(nullptr, {expert("flat")}, o); }), "margin");
  o = oracle();
  o.select_every = 0;
  EXPECT_EQ(test::error_of<std::exception>([&] { MixtureController(nullptr, {expert("flat")}, o); }),
            "select-every: expected a positive number of seconds");
  EXPECT_EQ(bad_value_key([&] { MixtureController(nullptr, {expert("flat")}, o); }), "select-every");
  o = oracle();
  o.min_dwell = -1;
  EXPECT_EQ(test::error_of<std::exception>([&] { MixtureController(nullptr, {expert("flat")}, o); }),
            "min-dwell: expected 0 or more seconds");
  EXPECT_EQ(bad_value_key([&] { MixtureController(nullptr, {expert("flat")}, o); }), "min-dwell");
  o = oracle();
  o.smooth = -0.5;
  EXPECT_EQ(test::error_of<std::exception>([&] { MixtureController(nullptr, {expert("flat")}, o); }),
            "smooth: expected 0 or more seconds");
  // A span past the longest episode overflowed its conversion to control steps: 1e308 s selected every step,
  // never held and never blended.
  for (double MixtureOptions::*span :
       {&MixtureOptions::select_every, &MixtureOptions::min_dwell, &MixtureOptions::blend, &MixtureOptions::smooth}) {
    o = oracle();
    o.*span = 1e308;
    const std::string e = test::error_of<std::exception>([&] { MixtureController(nullptr, {expert("flat")}, o); });
    EXPECT_NE(e.find(": expected at most 3600 seconds (the longest episode)"), std::string::npos) << e;
  }
  o = oracle();
  o.min_dwell = 3600;
  o.blend = 3600;
  o.select_every = 3600;
  EXPECT_NO_THROW(MixtureController(nullptr, {expert("flat")}, o));
  o = oracle();
  o.confidence = 1.5;
  EXPECT_EQ(test::error_of<std::exception>([&] { MixtureController(nullptr, {expert("flat")}, o); }),
            "confidence: expected a probability in [0, 1]");
  EXPECT_EQ(bad_value_key([&] { MixtureController(nullptr, {expert("flat")}, o); }), "confidence");
  // The shipped selector names kinds with no expert here: the error names the selector and the missing flag.
  const auto sel = selector::read_selector(app::share_path("policies/terrain.selector"));
  ASSERT_GT(sel->classes.size(), 1u);
  const std::string e =
      test::error_of<std::exception>([&] { MixtureController(sel, {expert("flat")}, MixtureOptions{}); });
  EXPECT_EQ(e.rfind(sel->path + ": selector class '", 0), 0u) << e;
  EXPECT_NE(e.find("has no expert: give --expert "), std::string::npos) << e;
}

TEST(MoeMixture, UnderTheConfidenceTheDefaultExpertActs) {
  // The shipped selector and the seven experts, one constant observation: every selection gives the same answer,
  // so the confidence just above its top probability keeps the default expert on, and at it the selector's
  // kind takes over.
  const auto sel = selector::read_selector(app::share_path("policies/terrain.selector"));
  const std::vector<Expert> experts = seven_experts();
  const std::array<float, task::kObsSize> obs = level_observation();
  std::array<float, task::kActionSize> action{};
  // Runs the window and one selection more; returns the acting expert and the selector's top (kind, probability).
  auto run = [&](const std::string& default_kind, double confidence) {
    MixtureOptions o;
    o.default_expert = default_kind;
    o.min_dwell = 0;
    o.confidence = confidence;
    MixtureController m(sel, experts, o);
    for (int t = 0; t < 300; ++t) m.act(obs.data(), 0.02 * t, action.data());
    io::Map r;
    m.annotate_step(r);
    const std::string bytes = r.bytes();
    msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
    const io::Fields f(oh.get(), "step");
    const std::vector<float> p = f.floats("probs");
    return std::make_tuple(f.string("expert"), f.string("selected"), *std::max_element(p.begin(), p.end()));
  };
  auto [acting, selected, top] = run("rough-down", 0);
  const std::string fallback = selected == "rough-down" ? "flat" : "rough-down";
  std::tie(acting, selected, top) = run(fallback, 0);
  EXPECT_EQ(acting, selected);  // no confidence asked: the selector's kind
  ASSERT_LT(top, 1.f);
  EXPECT_EQ(std::get<0>(run(fallback, std::nextafter(top, 2.f))), fallback);
  EXPECT_EQ(std::get<0>(run(fallback, top)), selected);
}

TEST(MoeMixture, SmoothingAveragesTheAnswersAndHandsOverLater) {
  // The shipped selector and the seven experts on two constant observations, level and pitched: each names its
  // own kind. With --smooth the hand-over reads the running average k s + (1 - k) p of the answers (k =
  // exp(-selection period / smooth), starting at the first answer), so after the change it switches later.
  const auto sel = selector::read_selector(app::share_path("policies/terrain.selector"));
  const std::vector<Expert> experts = seven_experts();
  const std::array<float, task::kObsSize> level = level_observation();
  std::array<float, task::kObsSize> pitched = level;
  pitched[3] = -0.3f;  // gravity tilted in x: nose up
  pitched[5] = -0.95f;
  std::array<float, task::kActionSize> action{};
  struct Step {
    std::string expert, selected;
    std::vector<float> probs, smoothed;
    long long selections;
  };
  // Runs 300 steps level, then 300 pitched; each step's record and the selection count so far.
  auto run = [&](double smooth) {
    MixtureOptions o;
    o.min_dwell = 0;
    o.smooth = smooth;
    MixtureController m(sel, experts, o);
    std::vector<Step> steps;
    for (int t = 0; t < 600; ++t) {
      m.act(t < 300 ? level.data() : pitched.data(), 0.02 * t, action.data());
      io::Map r, e;
      m.annotate_step(r);
      m.annotate_episode(e);
      const std::string rb = r.bytes(), eb = e.bytes();
      msgpack::object_handle ro = msgpack::unpack(rb.data(), rb.size()), eo = msgpack::unpack(eb.data(), eb.size());
      const io::Fields f(ro.get(), "step"), g(eo.get(), "episode");
      Step s{f.string("expert"), f.has("selected") ? f.string("selected") : "", {}, {}, g.integer("selections")};
      if (f.has("probs")) s.probs = f.floats("probs");
      if (f.has("smoothed")) s.smoothed = f.floats("smoothed");
      steps.push_back(s);
    }
    return steps;
  };
  const std::vector<Step> plain = run(0), smooth = run(1.0);
  ASSERT_NE(plain[299].selected, plain[599].selected);  // the two observations name two kinds
  EXPECT_TRUE(plain[599].smoothed.empty());              // no smoothing, no smoothed record
  const float keep = static_cast<float>(std::exp(-0.1 / 1.0));
  int checked = 0;
  for (size_t t = 1; t < smooth.size(); ++t) {
    if (smooth[t].selections == 0) continue;
    ASSERT_EQ(smooth[t].smoothed.size(), smooth[t].probs.size());
    EXPECT_EQ(smooth[t].probs, plain[t].probs) << t;  // the selector's answers are the same with or without
    for (size_t c = 0; c < smooth[t].probs.size(); ++c) {
      const float want = smooth[t].selections == 1 ? smooth[t].probs[c]
                         : smooth[t].selections == smooth[t - 1].selections
                             ? smooth[t - 1].smoothed[c]
                             : keep * smooth[t - 1].smoothed[c] + (1.f - keep) * smooth[t].probs[c];
      EXPECT_NEAR(smooth[t].smoothed[c], want, 1e-6) << t << " " << c;
      ++checked;
    }
    const auto& s = smooth[t].smoothed;
    EXPECT_EQ(smooth[t].selected, sel->classes[static_cast<size_t>(std::max_element(s.begin(), s.end()) - s.begin())]);
  }
  EXPECT_GT(checked, 1000);
  // The first step on which each run's acting expert is the pitched observation's kind's.
  auto first_on = [&](const std::vector<Step>& steps) {
    for (size_t t = 300; t < steps.size(); ++t)
      if (steps[t].expert == plain[599].selected) return static_cast<int>(t);
    return -1;
  };
  const int t_plain = first_on(plain), t_smooth = first_on(smooth);
  ASSERT_GT(t_plain, 300);
  ASSERT_GT(t_smooth, 0);
  EXPECT_GT(t_smooth, t_plain);
  // A time constant so short that nothing is kept still records the average, which is then each answer: the
  // records say what the header does, and the hand-over is the plain one's.
  const std::vector<Step> instant = run(1e-9);
  ASSERT_EQ(instant[599].smoothed.size(), instant[599].probs.size());
  EXPECT_EQ(instant[599].smoothed, instant[599].probs);
  EXPECT_EQ(first_on(instant), t_plain);
}
