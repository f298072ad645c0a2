// Adam against a hand computation, state round trip, and gradient-norm clipping.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <msgpack.hpp>

#include "core/error.hpp"
#include "nn/adam.hpp"

using namespace wh;
using namespace wh::nn;

TEST(NnAdam, MatchesHandComputation) {
  Adam adam(2);
  std::vector<float> p{1.0f, -2.0f};
  // Step 1: m = 0.1 g, v = 0.001 g^2, and the bias corrections undo both: p -= lr * g / (|g| + eps) = lr sign(g).
  const std::vector<float> g1{0.5f, -1.0f};
  adam.step(p.data(), g1.data(), 0.1);
  EXPECT_NEAR(p[0], 0.9, 1e-6);
  EXPECT_NEAR(p[1], -1.9, 1e-6);
  EXPECT_NEAR(adam.first_moment()[0], 0.05, 1e-8);
  EXPECT_NEAR(adam.second_moment()[1], 0.001, 1e-9);
  // Step 2: m = (0.055, -0.07), v = (2.5975e-4, 1.039e-3), corrections 1 - 0.9^2 = 0.19 and 1 - 0.999^2 = 0.001999;
  // p0 = 0.9 - 0.1 (0.055 / 0.19) / sqrt(2.5975e-4 / 0.001999) = 0.819695906.
  const std::vector<float> g2{0.1f, 0.2f};
  adam.step(p.data(), g2.data(), 0.1);
  EXPECT_NEAR(p[0], 0.819695906, 2e-6);
  EXPECT_NEAR(p[1], -1.848897394, 2e-6);
  // Step 3 with a lower learning rate (set per step) and a zero gradient on the second parameter.
  const std::vector<float> g3{-0.3f, 0.0f};
  adam.step(p.data(), g3.data(), 0.05);
  EXPECT_NEAR(p[0], 0.809160259, 2e-6);
  EXPECT_NEAR(p[1], -1.829146162, 2e-6);
  EXPECT_EQ(adam.steps(), 3);
}

TEST(NnAdam, TwoLearningRatesSplitTheArray) {
  // The first step moves every parameter by its rate times sign(g): 0.1 before the split, 0.01 from it on; the
  // moments are the same as with one rate.
  Adam adam(3);
  std::vector<float> p{1.0f, 1.0f, 1.0f};
  const std::vector<float> g{0.5f, -1.0f, 2.0f};
  adam.step(p.data(), g.data(), 0.1, 1, 0.01);
  EXPECT_NEAR(p[0], 0.9, 1e-6);
  EXPECT_NEAR(p[1], 1.01, 1e-6);
  EXPECT_NEAR(p[2], 0.99, 1e-6);
  EXPECT_NEAR(adam.first_moment()[2], 0.2, 1e-7);
  // A rate of 0 from the split on leaves those parameters where they are; a split past the end is one rate.
  adam.step(p.data(), g.data(), 0.1, 1, 0.0);
  EXPECT_FLOAT_EQ(p[1], 1.01f);
  EXPECT_FLOAT_EQ(p[2], 0.99f);
  Adam one(2), split(2);
  std::vector<float> a{0.3f, -0.2f}, b = a;
  one.step(a.data(), g.data(), 0.05);
  split.step(b.data(), g.data(), 0.05, 7, 0.9);
  EXPECT_EQ(a, b);
}

TEST(NnAdam, StateRoundTripContinuesIdentically) {
  Adam a(3);
  std::vector<float> p{0.1f, 0.2f, 0.3f};
  const std::vector<float> g{0.3f, -0.1f, 2.0f};
  a.step(p.data(), g.data(), 1e-3);
  const std::string bytes = a.to_map().bytes();
  auto oh = msgpack::unpack(bytes.data(), bytes.size());
  Adam b(3);
  b.load(io::Fields(oh.get(), "ckpt.mp: adam"));
  std::vector<float> pa = p, pb = p;
  a.step(pa.data(), g.data(), 1e-3);
  b.step(pb.data(), g.data(), 1e-3);
  EXPECT_EQ(pa, pb);
  EXPECT_EQ(b.steps(), 2);
  Adam wrong(4);
  EXPECT_THROW(wrong.load(io::Fields(oh.get(), "ckpt.mp: adam")), Error);
}

TEST(NnClipGradNorm, ScalesToMaxNorm) {
  std::vector<float> g{3.f, 4.f};
  EXPECT_DOUBLE_EQ(clip_grad_norm(g.data(), g.size(), 1.0), 5.0);
  EXPECT_NEAR(g[0], 0.6f, 1e-6);
  EXPECT_NEAR(g[1], 0.8f, 1e-6);
  EXPECT_NEAR(std::hypot(g[0], g[1]), 1.0, 1e-6);
  std::vector<float> small{0.3f, 0.4f};
  EXPECT_NEAR(clip_grad_norm(small.data(), small.size(), 1.0), 0.5, 1e-7);
  EXPECT_EQ(small[0], 0.3f);
  EXPECT_EQ(small[1], 0.4f);
}
