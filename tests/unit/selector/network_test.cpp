// The selector's networks (lib/selector/network): the convolutional candidate's gradients against central finite
// differences of its softmax cross-entropy, and both architectures through their record.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "nn/softmax.hpp"
#include "selector/network.hpp"

#include "../nn/nn_test_util.hpp"

using namespace wh;
using namespace wh::selector;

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
  nn::Matrix x = nn_test::random_matrix(net.inputs(), 4, rng, -2, 2);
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

TEST(SelectorNetwork, BothArchitecturesRoundTripThroughTheirRecord) {
  for (Arch arch : {Arch::mlp, Arch::conv}) {
    NetSpec spec;
    spec.arch = arch;
    spec.rows = 8;
    spec.channels = 2;
    spec.classes = 4;
    spec.hidden = {6};
    spec.conv_channels = 3;
    spec.kernel = 2;
    spec.stride = 2;
    SelectorNet net(spec);
    Rng rng(3);
    net.init(rng);
    const nn::Matrix x = nn_test::random_matrix(net.inputs(), 3, rng);
    const nn::Matrix logits = net.forward(x);
    EXPECT_EQ(logits.rows(), 4);
    EXPECT_EQ(logits.cols(), 3);
    const std::string bytes = net.to_map().bytes();
    msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
    std::unique_ptr<SelectorNet> back = SelectorNet::from_fields(io::Fields(oh.get(), "sel"));
    const NetSpec& b = back->spec();
    EXPECT_EQ(b.arch, arch);
    EXPECT_EQ(b.rows, 8);
    EXPECT_EQ(b.channels, 2);
    EXPECT_EQ(b.classes, 4);
    EXPECT_EQ(b.hidden, spec.hidden);
    if (arch == Arch::conv) {
      EXPECT_EQ(b, spec);  // an MLP's record has no convolution sizes
    }
    ASSERT_EQ(back->param_count(), net.param_count());
    const nn::Matrix again = back->forward(x);
    EXPECT_EQ(again, logits) << arch_name(arch);
  }
  EXPECT_EQ(arch_name(Arch::mlp), "mlp");
  EXPECT_EQ(parse_arch("conv", "--model"), Arch::conv);
  EXPECT_THROW(parse_arch("rnn", "--model"), UsageError);
}
