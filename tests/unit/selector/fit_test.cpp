// Fitting the selector (lib/selector/fit): both candidate networks learn a separable toy problem past a threshold
// on held-out episodes, the fit is the same for the same seed, a fitted selector survives its file, and data it
// cannot learn from is refused in words of its own.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "../test_support.hpp"
#include "selector/fit.hpp"
#include "nn/softmax.hpp"
#include "selector/network.hpp"
#include "selector/selector.hpp"

using namespace wh;
using namespace wh::selector;

namespace {

// Windows of 3 observations over 12 steps in three classes (flat, stairs-up, slope-up): class 1 has a step in
// channel 0 half-way through, class 2 a ramp in channel 1; everything under noise of the signals' size.
WindowSet toy_windows(int episodes, int per_episode, uint64_t seed) {
  WindowSet w;
  w.shape = {12, 1};
  w.obs_size = 3;
  w.control_dt = 0.02;
  w.layout.names = {"a", "b", "c"};
  Rng rng(seed);
  for (int e = 0; e < episodes; ++e) {
    const int cls = e % 3;
    for (int k = 0; k < per_episode; ++k) {
      for (int t = 0; t < 12; ++t)
        for (int c = 0; c < 3; ++c) {
          double v = rng.uniform(-1, 1);
          if (cls == 1 && c == 0 && t >= 6) v += 1.5;
          if (cls == 2 && c == 1) v += 0.25 * (t - 5.5);
          w.rows.push_back(static_cast<float>(v));
        }
      w.kind.push_back(cls == 0 ? 0 : cls == 1 ? 1 : 3);  // indices in terrain::all_kinds()
      w.level.push_back(1 + e % 10);
      w.episode.push_back(e);
      w.uniform.push_back(1);
    }
  }
  return w;
}

FitOptions toy_options(Arch arch) {
  FitOptions o;
  o.models = {arch};
  o.mlp_hidden = {16};
  o.conv_channels = 8;
  o.conv_kernel = 3;
  o.conv_stride = 1;
  o.conv_hidden = {8};
  o.epochs = 40;
  o.patience = 40;
  o.batch = 32;
  o.learning_rate = 3e-3;
  o.quiet = true;
  return o;
}

}  // namespace

TEST(SelectorFit, BothNetworksLearnASeparableProblemOnHeldOutEpisodes) {
  const WindowSet train = toy_windows(60, 10, 1);
  const WindowSet test = toy_windows(30, 10, 2);
  for (Arch arch : {Arch::mlp, Arch::conv}) {
    const FitResult r = fit_selector(train, &test, toy_options(arch));
    ASSERT_EQ(r.selector.classes, (std::vector<std::string>{"flat", "stairs-up", "slope-up"}));
    EXPECT_EQ(r.held_out, "test");
    EXPECT_GT(r.candidates[0].held_out.balanced, 0.9) << arch_name(arch);
    EXPECT_EQ(r.candidates[0].held_out.windows, 300);
    // Never windows of one episode on both sides of the split.
    EXPECT_EQ(r.train_episodes + r.validation_episodes, 60);
    EXPECT_EQ(r.train_windows + r.validation_windows, 600);
  }
}

TEST(SelectorFit, SameSeedSameSelectorAndTheFileRoundTrips) {
  const WindowSet train = toy_windows(30, 6, 3);
  FitOptions o = toy_options(Arch::conv);
  o.models = {Arch::mlp, Arch::conv};
  o.epochs = 5;
  const FitResult a = fit_selector(train, nullptr, o), b = fit_selector(train, nullptr, o);
  EXPECT_EQ(selector_map(a.selector).bytes(), selector_map(b.selector).bytes());
  EXPECT_EQ(a.held_out, "validation");

  const std::string path = (std::filesystem::temp_directory_path() / "wheely-selector-test.selector").string();
  write_selector(path, a.selector, "test", io::Map());
  const auto back = read_selector(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back->classes, a.selector.classes);
  EXPECT_EQ(back->shape.steps, 12);
  // The same probabilities from the file's network as from the fitted one.
  Classifier from_file(back);
  Classifier fitted(std::make_shared<Selector>(a.selector));
  const float* p = from_file.classify(train.window(0));
  std::vector<float> first(p, p + 3);
  const float* q = fitted.classify(train.window(0));
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(first[static_cast<size_t>(k)], q[k]);
  EXPECT_NEAR(first[0] + first[1] + first[2], 1.0, 1e-5);
}

TEST(SelectorFit, OneKindOrOneEpisodeIsAnError) {
  WindowSet one = toy_windows(3, 4, 5);
  for (int& k : one.kind) k = 0;
  EXPECT_THROW(fit_selector(one, nullptr, toy_options(Arch::mlp)), Error);
  WindowSet single = toy_windows(3, 4, 5);
  for (int& e : single.episode) e = 0;
  EXPECT_THROW(fit_selector(single, nullptr, toy_options(Arch::mlp)), Error);
}

TEST(SelectorFit, ATrainingSplitOfOneKindOrAnEmptyTestSetIsAnError) {
  // Two episodes of two kinds: one is held out for validation, so the training windows are all of one kind; the
  // fit wrote a two-class selector that had only ever seen one.
  WindowSet two = toy_windows(2, 4, 6);
  ASSERT_NE(two.kind.front(), two.kind.back());
  const std::string e = test::error_of([&] { fit_selector(two, nullptr, toy_options(Arch::mlp)); });
  EXPECT_NE(e.find("the training episodes (1 of 2, the rest held out for validation) are all of one terrain kind ("),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("a selector needs at least two"), std::string::npos) << e;
  // The program names itself: the library's words never do.
  EXPECT_EQ(e.find("selector-fit"), std::string::npos) << e;
  // A held-out set without windows is said to be empty, not to differ from the training windows.
  const WindowSet train = toy_windows(6, 4, 7), none;
  EXPECT_EQ(test::error_of([&] { fit_selector(train, &none, toy_options(Arch::mlp)); }),
            "the --test inputs hold no history windows (rollout --history-every)");
  WindowSet nothing;
  EXPECT_EQ(test::error_of([&] { fit_selector(nothing, nullptr, toy_options(Arch::mlp)); }),
            "the inputs hold no history windows (rollout --history-every)");
}

TEST(SelectorFit, ASelectorFileWhoseNormaliserSawNoSamplesIsRefused) {
  FitOptions o = toy_options(Arch::mlp);
  o.epochs = 1;
  FitResult r = fit_selector(toy_windows(6, 4, 8), nullptr, o);
  r.selector.normalizer = nn::RunningNormalizer(r.selector.obs_size());
  const std::string path = (std::filesystem::temp_directory_path() / "wheely-selector-count0.selector").string();
  write_selector(path, r.selector, "test", io::Map());
  const std::string e = test::error_of([&] { read_selector(path); });
  std::filesystem::remove(path);
  EXPECT_NE(e.find("field 'count': expected a positive number of samples"), std::string::npos) << e;
  EXPECT_EQ(e.rfind(path, 0), 0u) << e;
}

TEST(SelectorFit, ASelectorWithAControlPeriodNoRunGivesIsNeitherWrittenNorRead) {
  FitOptions o = toy_options(Arch::mlp);
  o.epochs = 1;
  FitResult r = fit_selector(toy_windows(6, 4, 8), nullptr, o);
  const std::string path = (std::filesystem::temp_directory_path() / "wheely-selector-dt.selector").string();
  // 1e308 s gave window_s inf in the file.
  Selector huge = r.selector;
  huge.control_dt = 1e308;
  EXPECT_EQ(test::error_of([&] { write_selector(path, huge, "test", io::Map()); }),
            "selector: control_dt: expected a control period of 1e-05 to 50 s (--dt times --decimation), got 1e+308");
  EXPECT_FALSE(std::filesystem::exists(path));
  // A file that says so (written by hand) is refused on reading.
  write_selector(path, r.selector, "test", io::Map());
  std::string bytes = test::read_file(path);
  const std::string dt = io::Map().put("control_dt", 0.02).bytes().substr(1);  // the key and its float64
  ASSERT_NE(bytes.find(dt), std::string::npos);
  bytes.replace(bytes.find(dt), dt.size(), io::Map().put("control_dt", 1e308).bytes().substr(1));
  std::ofstream(path, std::ios::binary) << bytes;
  const std::string e = test::error_of([&] { read_selector(path); });
  std::filesystem::remove(path);
  EXPECT_EQ(e.rfind(path, 0), 0u) << e;
  EXPECT_NE(e.find("field 'control_dt': expected a control period of 1e-05 to 50 s"), std::string::npos) << e;
}

TEST(SelectorFit, TestWindowsThatDifferSayFromWhichFileAndInWhat) {
  // It said "in length, rate, robot or observations", naming no file.
  WindowSet train = toy_windows(6, 4, 7);
  train.source = "train.mp";
  auto differs = [&](const std::function<void(WindowSet&)>& change) {
    WindowSet held = toy_windows(6, 4, 9);
    held.source = "held.mp";
    change(held);
    return test::error_of([&] { fit_selector(train, &held, toy_options(Arch::mlp)); });
  };
  const std::string start = "held.mp: --test windows differ from the training windows (train.mp) in ";
  EXPECT_EQ(differs([](WindowSet& w) { w.control_dt = 0.01; }), start + "control period: 0.01 s against 0.02 s");
  EXPECT_EQ(differs([](WindowSet& w) { w.shape.steps = 24; }), start + "length: 24 steps against 12");
  EXPECT_EQ(differs([](WindowSet& w) { w.shape.every = 2; }), start + "rate: every 2 steps against every 1");
  EXPECT_EQ(differs([](WindowSet& w) { w.robot = "go2w_description"; }), start + "robot: 'go2w_description' against ''");
  EXPECT_EQ(differs([](WindowSet& w) { w.layout.names[2] = "d"; }).rfind(start + "observations: ", 0), 0u);
  EXPECT_EQ(differs([](WindowSet&) {}), "");
}
