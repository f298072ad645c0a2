// The running normaliser against a direct mean and variance, merging, the normalising formula, and round trips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <msgpack.hpp>

#include "core/rng.hpp"
#include "core/error.hpp"
#include "nn/normalizer.hpp"

using namespace wh;
using namespace wh::nn;

namespace {

Matrix samples(int rows, int cols, Rng& rng) {
  Matrix m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = static_cast<float>(3.0 * i - 1.0 + (i + 1) * rng.normal());
  return m;
}

}  // namespace

TEST(NnNormalizer, MatchesDirectMeanAndVariance) {
  Rng rng(4);
  const Matrix all = samples(3, 1000, rng);
  RunningNormalizer n(3);
  // Uneven batches, one of a single sample.
  int start = 0;
  for (int size : {1, 10, 300, 689}) {
    n.update(all.middleCols(start, size));
    start += size;
  }
  ASSERT_EQ(start, 1000);
  EXPECT_EQ(n.count(), 1000);
  for (int i = 0; i < 3; ++i) {
    double mean = 0;
    for (int j = 0; j < 1000; ++j) mean += all(i, j);
    mean /= 1000;
    double var = 0;
    for (int j = 0; j < 1000; ++j) var += (all(i, j) - mean) * (all(i, j) - mean);
    var /= 1000;
    EXPECT_NEAR(n.mean()[i], mean, 1e-12 * std::max(1.0, std::fabs(mean)));
    EXPECT_NEAR(n.variance()[i], var, 1e-10 * var);
  }
}

TEST(NnNormalizer, MergeEqualsOneRun) {
  Rng rng(9);
  const Matrix all = samples(2, 500, rng);
  RunningNormalizer one(2), a(2), b(2);
  one.update(all);
  a.update(all.leftCols(123));
  b.update(all.rightCols(377));
  a.merge(b);
  EXPECT_EQ(a.count(), 500);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(a.mean()[i], one.mean()[i], 1e-12);
    EXPECT_NEAR(a.variance()[i], one.variance()[i], 1e-10);
  }
}

TEST(NnNormalizer, NormalizesAndClips) {
  RunningNormalizer n(2, NormalizerConfig{0.01, 5.0});
  Matrix x(2, 4);
  x << 1, 3, 1, 3,  // mean 2, std 1
      10, 10, 10, 10;  // constant: std 0, so the scale is 1 / eps
  n.update(x);
  Matrix in(2, 3);
  in << 2, 4, -100, 10, 10.01f, 10.1f;
  Matrix out(2, 3);
  n.normalize(in, out);
  EXPECT_NEAR(out(0, 0), 0.0, 1e-6);
  EXPECT_NEAR(out(0, 1), 2.0 / 1.01, 1e-6);
  EXPECT_EQ(out(0, 2), -5.0f);
  EXPECT_NEAR(out(1, 0), 0.0, 1e-6);
  EXPECT_NEAR(out(1, 1), 1.0, 1e-3);
  EXPECT_EQ(out(1, 2), 5.0f);
  // In place.
  n.normalize(in, in);
  EXPECT_EQ(in, out);
  // shift() and scale() are what it applies, float for float (the exporters write them out).
  EXPECT_EQ(n.shift()(0), 2.f);
  EXPECT_EQ(n.shift()(1), 10.f);
  EXPECT_EQ(n.scale()(0), static_cast<float>(1.0 / 1.01));
  EXPECT_EQ(n.scale()(1), static_cast<float>(1.0 / 0.01));
  Matrix raw(2, 3);
  raw << 2, 4, -100, 10, 10.01f, 10.1f;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 2; ++i)
      EXPECT_EQ(out(i, j), std::clamp((raw(i, j) - n.shift()(i)) * n.scale()(i), -5.f, 5.f)) << i << " " << j;
}

TEST(NnNormalizer, SerialisationRoundTripIsExact) {
  Rng rng(2);
  RunningNormalizer n(4, NormalizerConfig{1e-3, 10.0});
  n.update(samples(4, 77, rng));
  const std::string bytes = n.to_map().bytes();
  auto oh = msgpack::unpack(bytes.data(), bytes.size());
  RunningNormalizer back = RunningNormalizer::from_fields(io::Fields(oh.get(), "policy.mp: normalizer"));
  EXPECT_EQ(back.count(), n.count());
  EXPECT_EQ(back.mean(), n.mean());
  EXPECT_EQ(back.variance(), n.variance());
  EXPECT_EQ(back.config().eps, 1e-3);
  EXPECT_EQ(back.config().clip, 10.0);
  const Matrix x = samples(4, 5, rng);
  Matrix y1(4, 5), y2(4, 5);
  n.normalize(x, y1);
  back.normalize(x, y2);
  EXPECT_EQ(y1, y2);
  // Continuing both gives the same state.
  const Matrix more = samples(4, 9, rng);
  n.update(more);
  back.update(more);
  EXPECT_EQ(back.mean(), n.mean());
  EXPECT_EQ(back.variance(), n.variance());
}

TEST(NnNormalizer, RejectsBadRecords) {
  io::Map m;
  m.put("dim", 2).put("count", 3.0).put("mean", std::vector<double>{0, 1}).put("m2", std::vector<double>{1, -1});
  m.put("eps", 0.01).put("clip", 5.0);
  const std::string bytes = m.bytes();
  auto oh = msgpack::unpack(bytes.data(), bytes.size());
  try {
    RunningNormalizer::from_fields(io::Fields(oh.get(), "policy.mp: normalizer"));
    FAIL() << "accepted a negative m2";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "policy.mp: normalizer: field 'm2': expected non-negative sums of squared deviations");
  }
  EXPECT_THROW(RunningNormalizer(0), UsageError);
  RunningNormalizer n(3);
  EXPECT_THROW(n.update(Matrix::Zero(2, 4)), Error);
}

TEST(NnNormalizer, OneThatIsAppliedMustHaveSeenSamples) {
  // A fresh normaliser (count 0) divides every value by eps alone: a reader that normalises with it refuses it.
  const std::string bytes = RunningNormalizer(2).to_map().bytes();
  auto oh = msgpack::unpack(bytes.data(), bytes.size());
  const io::Fields f(oh.get(), "terrain.selector: normalizer");
  EXPECT_EQ(RunningNormalizer::from_fields(f).count(), 0.0);  // one only gathered into (a checkpoint's) may be empty
  try {
    RunningNormalizer::from_fields(f, true);
    FAIL() << "accepted an applied normaliser with count 0";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "terrain.selector: normalizer: field 'count': expected a positive number of samples (with "
                           "none, every observation would be divided by eps alone)");
  }
}
