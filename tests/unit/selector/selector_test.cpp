// The selector: both candidate networks learn a separable toy problem past a threshold on held-out episodes,
// the fit is the same for the same seed, and a selector survives its file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/rng.hpp"
#include "io/error.hpp"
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

TEST(SelectorWindow, SubsampleEndsAtTheNewestRow) {
  const WindowShape s{10, 4};  // rows 1, 5, 9
  EXPECT_EQ(s.rows(), 3);
  EXPECT_EQ(s.first(), 1);
  std::vector<float> window(10 * 2), out(3 * 2);
  for (int i = 0; i < 20; ++i) window[static_cast<size_t>(i)] = static_cast<float>(i);
  subsample(s, 2, window.data(), out.data());
  EXPECT_EQ(out, (std::vector<float>{2, 3, 10, 11, 18, 19}));
}

TEST(SelectorNetwork, ConvGradientsAgreeWithFiniteDifferences) {
  NetSpec spec;
  spec.arch = Arch::conv;
  spec.rows = 9;
  spec.channels = 3;
  spec.classes = 3;
  spec.hidden = {5};
  spec.conv_channels = 4;
  spec.kernel = 3;
  spec.stride = 2;
  SelectorNet net(spec);
  Rng rng(7);
  net.init(rng);
  nn::Matrix x(net.inputs(), 4);
  for (int j = 0; j < x.cols(); ++j)
    for (int i = 0; i < x.rows(); ++i) x(i, j) = static_cast<float>(rng.uniform(-2, 2));
  const std::vector<int> labels{0, 2, 1, 2};
  nn::Matrix grad(3, 4);
  auto loss = [&] { return nn::softmax_cross_entropy(net.forward(x), labels.data(), nullptr, grad); };
  loss();
  net.backward(grad);
  const std::vector<float> analytic(net.grads(), net.grads() + net.param_count());
  const float h = 1e-3f;
  int checked = 0;
  for (size_t p = 0; p < net.param_count(); p += 3) {
    const float keep = net.params()[p];
    net.params()[p] = keep + h;
    const double up = loss();
    net.params()[p] = keep - h;
    const double down = loss();
    net.params()[p] = keep;
    EXPECT_NEAR(analytic[p], (up - down) / (2 * h), 2e-3) << "parameter " << p;
    ++checked;
  }
  EXPECT_GT(checked, 30);
}
