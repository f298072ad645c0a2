// The student's network (lib/nn/conv_mlp): the head reads the current frame and the activated convolution, every
// parameter's gradient matches central finite differences, and its records round-trip; sizes out of range refused.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <msgpack.hpp>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "nn/conv_mlp.hpp"
#include "nn_test_util.hpp"

using namespace wh;
using namespace wh::nn;

namespace {

ConvMlpSpec small_spec() {
  ConvMlpSpec s;
  s.frame_rows = 3;
  s.frames = 5;
  s.channels = 2;
  s.kernel = 3;
  s.stride = 2;  // 2 output steps: 4 features
  s.hidden = {6};
  s.outputs = 2;
  s.activation = Activation::tanh;
  return s;
}

}  // namespace

TEST(NnConvMlp, HeadReadsTheCurrentFrameAndTheActivatedConvolution) {
  const ConvMlpSpec spec = small_spec();
  ConvMlp net(spec);
  Rng rng(3);
  net.init(rng);
  EXPECT_EQ(spec.inputs(), 15);
  EXPECT_EQ(spec.encoded_rows(), 4);
  EXPECT_EQ(net.head().inputs(), 3 + 4);
  const Matrix x = nn_test::random_matrix(spec.inputs(), 3, rng);
  const Matrix y = net.forward(x);
  // The same by its parts: conv, tanh, [frame 0 | features] into the head.
  std::vector<float> cp(net.params(), net.params() + spec.conv_spec().param_count()), cg(cp.size());
  Conv1d conv(spec.conv_spec(), cp.data(), cg.data());
  Matrix enc(spec.encoded_rows(), 3);
  conv.forward(x, enc);
  Matrix in(7, 3);
  in.topRows(3) = x.topRows(3);
  in.bottomRows(4) = enc.array().tanh().matrix();
  Mlp head(spec.head_spec());
  std::copy(net.head().params(), net.head().params() + head.param_count(), head.params());
  const Matrix want = head.forward(in);
  EXPECT_LT((y - want).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(NnConvMlp, GradientsMatchFiniteDifferences) {
  for (const Activation act : {Activation::tanh, Activation::elu}) {
    ConvMlpSpec spec = small_spec();
    spec.activation = act;
    ConvMlp net(spec);
    Rng rng(5);
    net.init(rng);
    const Matrix x = nn_test::random_matrix(spec.inputs(), 4, rng);
    const Matrix r = nn_test::random_matrix(spec.outputs, 4, rng);
    auto loss = [&]() { return static_cast<double>((net.forward(x).array() * r.array()).sum()); };
    loss();
    net.backward(x, r);
    const std::vector<float> grads(net.grads(), net.grads() + net.param_count());
    for (size_t p = 0; p < grads.size(); ++p) {
      const float keep = net.params()[p];
      net.params()[p] = keep + 1e-3f;
      const double up = loss();
      net.params()[p] = keep - 1e-3f;
      const double down = loss();
      net.params()[p] = keep;
      EXPECT_NEAR(grads[p], (up - down) / 2e-3, 3e-3) << "parameter " << p << (p < spec.conv_spec().param_count() ? " (conv)" : " (head)");
    }
  }
}

TEST(NnConvMlp, RecordsRoundTripAndBadShapesAreRefused) {
  const ConvMlpSpec spec = small_spec();
  ConvMlp net(spec);
  Rng rng(9);
  net.init(rng);
  const std::string cb = net.conv_map().bytes(), hb = net.head().to_map().bytes();
  msgpack::object_handle co = msgpack::unpack(cb.data(), cb.size()), ho = msgpack::unpack(hb.data(), hb.size());
  const io::Fields cf(co.get(), "p: encoder"), hf(ho.get(), "p: actor");
  EXPECT_TRUE(ConvMlp::spec_from_fields(cf, hf) == spec);
  ConvMlp back(spec);
  back.load(cf, hf);
  EXPECT_TRUE(std::equal(net.params(), net.params() + net.param_count(), back.params()));

  ConvMlpSpec bad = spec;
  bad.kernel = 6;  // longer than the 5 frames
  EXPECT_THROW(bad.validate("student"), UsageError);
  bad = spec;
  bad.channels = 0;
  EXPECT_THROW(bad.validate("student"), UsageError);
  // A head that does not read one frame and the features.
  ConvMlpSpec other = spec;
  other.stride = 1;  // 3 output steps: 6 features
  const std::string ob = ConvMlp(other).conv_map().bytes();
  msgpack::object_handle oo = msgpack::unpack(ob.data(), ob.size());
  EXPECT_THROW(ConvMlp::spec_from_fields(io::Fields(oo.get(), "p: encoder"), hf), Error);
}
