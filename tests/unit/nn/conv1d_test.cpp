// The 1-D convolution (lib/nn/conv1d): its forward against a direct sum and its gradients (parameters and input)
// against central finite differences; its size checks and its spec record.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <msgpack.hpp>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "nn/conv1d.hpp"
#include "nn_test_util.hpp"

using namespace wh;
using namespace wh::nn;

namespace {

// sum(y .* r) of the convolution of x, in double, straight from the definition.
double conv_loss(const Conv1dSpec& s, const std::vector<float>& params, const Matrix& x, const Matrix& r) {
  const int patch = s.kernel * s.channels;
  double loss = 0;
  for (int j = 0; j < x.cols(); ++j)
    for (int o = 0; o < s.out_steps(); ++o)
      for (int c = 0; c < s.out_channels; ++c) {
        double y = params[static_cast<size_t>(s.out_channels) * patch + c];
        for (int k = 0; k < s.kernel; ++k)
          for (int i = 0; i < s.channels; ++i)
            y += static_cast<double>(params[static_cast<size_t>((k * s.channels + i) * s.out_channels + c)]) *
                 x((o * s.stride + k) * s.channels + i, j);
        loss += y * r(o * s.out_channels + c, j);
      }
  return loss;
}

}  // namespace

TEST(NnConv1d, ForwardAndGradientsAgreeWithTheDefinition) {
  const Conv1dSpec spec{3, 9, 4, 3, 2};  // 3 channels over 9 steps, 4 filters of 3 steps, stride 2: 4 outputs
  std::vector<float> params(spec.param_count()), grads(spec.param_count());
  Conv1d conv(spec, params.data(), grads.data());
  Rng rng(11);
  conv.init(rng);
  const Matrix x = nn_test::random_matrix(conv.inputs(), 2, rng);
  const Matrix r = nn_test::random_matrix(conv.outputs(), 2, rng);
  Matrix y(conv.outputs(), 2);
  conv.forward(x, y);
  EXPECT_NEAR((y.cast<double>().array() * r.cast<double>().array()).sum(), conv_loss(spec, params, x, r), 1e-4);

  Matrix dx;
  conv.backward(x, r, &dx);
  const float h = 1e-2f;
  for (size_t p = 0; p < params.size(); ++p) {
    const float keep = params[p];
    params[p] = keep + h;
    const double up = conv_loss(spec, params, x, r);
    params[p] = keep - h;
    const double down = conv_loss(spec, params, x, r);
    params[p] = keep;
    EXPECT_NEAR(grads[p], (up - down) / (2 * h), 1e-3) << "parameter " << p;
  }
  for (int j = 0; j < x.cols(); ++j)
    for (int i = 0; i < x.rows(); ++i) {
      Matrix up = x, down = x;
      up(i, j) += h;
      down(i, j) -= h;
      EXPECT_NEAR(dx(i, j), (conv_loss(spec, params, up, r) - conv_loss(spec, params, down, r)) / (2 * h), 1e-3)
          << "input " << i << "," << j;
    }
}

TEST(NnConv1d, SizesAreCheckedAndTheSpecRoundTrips) {
  const Conv1dSpec spec{3, 9, 4, 3, 2};
  EXPECT_EQ(spec.out_steps(), 4);
  EXPECT_EQ(spec.param_count(), 4u * 3u * 3u + 4u);
  EXPECT_NO_THROW(spec.validate("sel"));
  try {
    Conv1dSpec{3, 2, 4, 3, 1}.validate("sel");
    ADD_FAILURE() << "a kernel longer than the steps was accepted";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "sel: a kernel of 3 steps does not fit 2 input steps");
  }
  try {
    Conv1dSpec{0, 9, 4, 3, 1}.validate("sel");
    ADD_FAILURE() << "zero channels were accepted";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "sel: convolution sizes must be in [1, 65536]");
  }
  std::vector<float> params(spec.param_count()), grads(spec.param_count());
  const Conv1d conv(spec, params.data(), grads.data());
  const std::string bytes = conv.spec_map().bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  EXPECT_EQ(Conv1d::spec_from_fields(io::Fields(oh.get(), "conv")), spec);
}
