// Comm's reductions: one process leaves data alone; with several, every rank's values are reduced in rank order.
#include "core/comm.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "nn/normalizer.hpp"

namespace {

// Rank 0 of a two-process run whose other process always sends `other` (the same size as what rank 0 sends).
class TwoRanks : public wh::Comm {
 public:
  explicit TwoRanks(std::string other) : other_(std::move(other)) {}
  int size() const override { return 2; }
  void all_gather_raw(const void* in, size_t bytes, void* out) override {
    ASSERT_EQ(bytes, other_.size());
    std::memcpy(out, in, bytes);
    std::memcpy(static_cast<char*>(out) + bytes, other_.data(), bytes);
  }

 private:
  std::string other_;
};

template <typename T>
std::string bytes_of(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

}  // namespace

TEST(Comm, OneProcessLeavesDataAlone) {
  wh::Comm one;
  std::vector<float> g{1.5f, -2.f}, scratch;
  one.mean_in_rank_order(g.data(), g.size(), scratch);
  EXPECT_EQ(g, (std::vector<float>{1.5f, -2.f}));
  EXPECT_TRUE(one.any(true));
  EXPECT_FALSE(one.any(false));
}

TEST(Comm, MeansAndSumsOverTwoRanks) {
  TwoRanks two(bytes_of(std::vector<float>{3.f, 4.f}));
  std::vector<float> g{1.f, -2.f}, scratch;
  two.mean_in_rank_order(g.data(), g.size(), scratch);
  EXPECT_EQ(g, (std::vector<float>{2.f, 1.f}));
  TwoRanks sums(bytes_of(std::vector<double>{0.25}));
  std::vector<double> d{0.5}, dscratch;
  sums.sum_in_rank_order(d.data(), 1, dscratch);
  EXPECT_DOUBLE_EQ(d[0], 0.75);
  TwoRanks flag(std::string(1, '\1'));
  EXPECT_TRUE(flag.any(false));  // the other process saw a signal
}

TEST(Comm, PackedNormaliserMomentsMergeAsTheSamples) {
  // Two processes' batches merged through pack/merge_packed equal one normaliser fed both batches.
  wh::nn::Matrix a(2, 3), b(2, 2);
  a << 1, 2, 3, -1, 0, 4;
  b << 5, 7, 2, 2;
  wh::nn::RunningNormalizer both(2), first(2), second(2), merged(2);
  both.update(a);
  both.update(b);
  first.update(a);
  second.update(b);
  std::vector<double> pa(first.packed_size()), pb(second.packed_size());
  first.pack(pa.data());
  second.pack(pb.data());
  merged.merge_packed(pa.data());
  merged.merge_packed(pb.data());
  EXPECT_DOUBLE_EQ(merged.count(), 5);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(merged.mean()[i], both.mean()[i], 1e-12);
    EXPECT_NEAR(merged.variance()[i], both.variance()[i], 1e-12);
  }
  merged.clear();
  EXPECT_EQ(merged.count(), 0);
}
