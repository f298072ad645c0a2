// The MLP: forward against an independent double-precision forward, backward against central finite differences
// of that reference, PyTorch's initialisation bounds, batch independence, and serialisation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <utility>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "nn/mlp.hpp"
#include "reference_mlp.hpp"
#include "nn_test_util.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::nn;

namespace {

// Random inputs in [-kSpread, kSpread], enough to put ELU pre-activations on both sides of zero.
constexpr double kSpread = 2;

// L = sum_ij c_ij y_ij over a batch, in double through the reference forward.
double reference_loss(const MlpSpec& spec, const std::vector<double>& p, const Matrix& x, const Matrix& c) {
  double loss = 0;
  for (int j = 0; j < x.cols(); ++j) {
    std::vector<double> xi(static_cast<size_t>(x.rows()));
    for (int i = 0; i < x.rows(); ++i) xi[static_cast<size_t>(i)] = x(i, j);
    const std::vector<double> y = reference::reference_forward(spec, p.data(), xi);
    for (int i = 0; i < c.rows(); ++i) loss += c(i, j) * y[static_cast<size_t>(i)];
  }
  return loss;
}

void check_gradients(Activation act) {
  Rng rng(11);
  const MlpSpec spec{3, {5, 4}, 2, act};
  Mlp net(spec);
  net.init(rng);
  const int batch = 6;
  const Matrix x = nn_test::random_matrix(3, batch, rng, -kSpread, kSpread);
  const Matrix c = nn_test::random_matrix(2, batch, rng, -kSpread, kSpread);
  std::vector<double> p(net.params(), net.params() + net.param_count());

  const ConstMatrixMap y = net.forward(x);
  for (int j = 0; j < batch; ++j) {
    std::vector<double> xi{x(0, j), x(1, j), x(2, j)};
    const std::vector<double> ref = reference::reference_forward(spec, p.data(), xi);
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(y(i, j), ref[static_cast<size_t>(i)], 1e-5);
  }
  const ConstMatrixMap gx = net.backward(c, true);
  ASSERT_EQ(gx.rows(), 3);
  ASSERT_EQ(gx.cols(), batch);

  const double h = 1e-6;
  for (size_t k = 0; k < p.size(); ++k) {
    std::vector<double> pp = p, pm = p;
    pp[k] += h;
    pm[k] -= h;
    const double fd = (reference_loss(spec, pp, x, c) - reference_loss(spec, pm, x, c)) / (2 * h);
    EXPECT_NEAR(net.grads()[k], fd, 1e-4 * std::max(1.0, std::fabs(fd))) << "parameter " << k;
  }
  for (int j = 0; j < batch; ++j) {
    for (int i = 0; i < 3; ++i) {
      Matrix xp = x, xm = x;
      xp(i, j) += 1e-3f;
      xm(i, j) -= 1e-3f;
      // The perturbation is float-representable, so the FD in double is exact up to the cubic term.
      const double step = static_cast<double>(xp(i, j)) - static_cast<double>(xm(i, j));
      const double fd = (reference_loss(spec, p, xp, c) - reference_loss(spec, p, xm, c)) / step;
      EXPECT_NEAR(gx(i, j), fd, 1e-3 * std::max(1.0, std::fabs(fd))) << "input " << i << "," << j;
    }
  }
}

}  // namespace

TEST(NnMlp, ParamCountAndLayout) {
  const MlpSpec spec{48, {512, 256, 128}, 16, Activation::elu};
  EXPECT_EQ(spec.param_count(), size_t(48 * 512 + 512 + 512 * 256 + 256 + 256 * 128 + 128 + 128 * 16 + 16));
  Mlp net(spec);
  EXPECT_EQ(net.layer_count(), 4);
  EXPECT_EQ(net.weight(0).data(), net.params());
  EXPECT_EQ(net.bias(0).data(), net.params() + 48 * 512);
  EXPECT_EQ(net.weight(1).data(), net.params() + 48 * 512 + 512);
  EXPECT_EQ(net.bias(3).data() + 16, net.params() + net.param_count());
}

TEST(NnMlp, BackwardMatchesFiniteDifferencesElu) { check_gradients(Activation::elu); }
TEST(NnMlp, BackwardMatchesFiniteDifferencesTanh) { check_gradients(Activation::tanh); }
TEST(NnMlp, BackwardMatchesFiniteDifferencesRelu) { check_gradients(Activation::relu); }

TEST(NnMlp, InitIsPytorchUniformFanIn) {
  Rng rng(3);
  Mlp net(MlpSpec{64, {100}, 7, Activation::elu});
  net.init(rng);
  for (int l = 0; l < 2; ++l) {
    const double bound = 1.0 / std::sqrt(l == 0 ? 64.0 : 100.0);
    const ConstMatrixMap w = std::as_const(net).weight(l);
    const ConstVectorMap b = std::as_const(net).bias(l);
    EXPECT_LE(w.cwiseAbs().maxCoeff(), bound);
    EXPECT_LE(b.cwiseAbs().maxCoeff(), bound);
    // A uniform sample fills the interval: the extremes come near the bound and the mean near zero.
    EXPECT_GT(w.maxCoeff(), 0.95 * bound);
    EXPECT_LT(w.minCoeff(), -0.95 * bound);
    EXPECT_NEAR(w.mean(), 0.0, 0.1 * bound);
    // Variance of U(-a, a) is a^2 / 3.
    const double var = (w.array() - w.mean()).square().mean();
    EXPECT_NEAR(var, bound * bound / 3, 0.1 * bound * bound / 3);
  }
  Rng rng2(3);
  Mlp again(MlpSpec{64, {100}, 7, Activation::elu});
  again.init(rng2);
  EXPECT_EQ(0, std::memcmp(net.params(), again.params(), net.param_count() * sizeof(float)));
}

TEST(NnMlp, BatchColumnsAreIndependent) {
  Rng rng(5);
  Mlp net(MlpSpec{6, {32, 16}, 3, Activation::elu});
  net.init(rng);
  const Matrix x = nn_test::random_matrix(6, 37, rng, -kSpread, kSpread);
  const Matrix all = net.forward(x);
  for (int j = 0; j < 37; ++j) {
    const Matrix one = net.forward(x.col(j));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(one(i, 0), all(i, j), 1e-5);
  }
  EXPECT_GE(net.capacity(), 37);
}

TEST(NnMlp, BackwardWritesRatherThanAccumulates) {
  Rng rng(8);
  Mlp net(MlpSpec{2, {3}, 1, Activation::elu});
  net.init(rng);
  const Matrix x = nn_test::random_matrix(2, 4, rng, -kSpread, kSpread);
  const Matrix g = Matrix::Ones(1, 4);
  net.forward(x);
  net.backward(g);
  const std::vector<float> first(net.grads(), net.grads() + net.param_count());
  net.forward(x);
  net.backward(g);
  for (size_t k = 0; k < first.size(); ++k) EXPECT_EQ(net.grads()[k], first[k]);
}

TEST(NnMlp, ShapeMismatchIsAnError) {
  Mlp net(MlpSpec{3, {4}, 2, Activation::elu});
  EXPECT_THROW(net.forward(Matrix::Zero(2, 5)), Error);
  net.forward(Matrix::Zero(3, 5));
  EXPECT_THROW(net.backward(Matrix::Zero(2, 4)), Error);
  EXPECT_THROW(Mlp(MlpSpec{0, {4}, 2, Activation::elu}), UsageError);
  EXPECT_THROW(parse_activation("gelu", "config"), UsageError);
}

TEST(NnMlp, SerialisationRoundTripIsExact) {
  Rng rng(21);
  Mlp net(MlpSpec{5, {7, 6}, 3, Activation::tanh});
  net.init(rng);
  auto oh = test::unpack(net.to_map());
  io::Fields f(oh.get(), "policy.mp: actor");
  Mlp back = Mlp::from_fields(f);
  EXPECT_TRUE(back.spec() == net.spec());
  EXPECT_EQ(0, std::memcmp(net.params(), back.params(), net.param_count() * sizeof(float)));
  const Matrix x = nn_test::random_matrix(5, 4, rng, -kSpread, kSpread);
  const Matrix y1 = net.forward(x);
  const Matrix y2 = back.forward(x);
  EXPECT_EQ(y1, y2);
  // load() into a network of the same shape.
  Mlp other(MlpSpec{5, {7, 6}, 3, Activation::tanh});
  other.load(f);
  EXPECT_EQ(0, std::memcmp(net.params(), other.params(), net.param_count() * sizeof(float)));
}

TEST(NnMlp, SerialisationRejectsBadRecords) {
  auto message = [](const io::Map& m) -> std::string {
    auto oh = test::unpack(m);
    try {
      Mlp::from_fields(io::Fields(oh.get(), "net.mp"));
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  auto base = [](std::vector<int> hidden, std::string act, std::vector<float> params) {
    io::Map m;
    m.put("inputs", 2).put("hidden", hidden).put("outputs", 1).put("activation", act).put("params", params);
    return m;
  };
  EXPECT_EQ(message(base({2}, "elu", std::vector<float>(9, 0.f))), "");
  EXPECT_EQ(message(base({2}, "elu", std::vector<float>(8, 0.f))),
            "net.mp: field 'params': expected an array of 9 numbers");
  EXPECT_EQ(message(base({0}, "elu", {})), "net.mp: field 'hidden': expected an array of at most 64 integers from 1 to 65536");
  EXPECT_EQ(message(base({2}, "swish", std::vector<float>(9, 0.f))), "net.mp: field 'activation': expected elu, relu or tanh");
  std::vector<float> inf(9, 0.f);
  inf[4] = INFINITY;
  EXPECT_EQ(message(base({2}, "elu", inf)), "net.mp: field 'params': expected finite float32 numbers (element 4 is not)");
  io::Map missing;
  missing.put("inputs", 2);
  EXPECT_EQ(message(missing), "net.mp: field 'outputs': expected to be present");
  // A record of another shape cannot be loaded into this network.
  Mlp net(MlpSpec{2, {3}, 1, Activation::elu});
  auto oh = test::unpack(base({2}, "elu", std::vector<float>(9, 0.f)));
  EXPECT_THROW(net.load(io::Fields(oh.get(), "net.mp")), Error);
}
