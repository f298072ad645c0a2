// The blind history (lib/control/frame_history): the current observation first, then frames `stride` steps back,
// the episode's first observation standing in before it; its state round-trips; layouts out of range refused.
#include <gtest/gtest.h>

#include <array>

#include "control/frame_history.hpp"
#include "core/error.hpp"
#include "task/observation.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::control;

namespace {

std::array<float, task::kObsSize> obs_of(float v) {
  std::array<float, task::kObsSize> o{};
  o.fill(v);
  return o;
}

}  // namespace

TEST(FrameHistory, CurrentFirstThenEveryStrideStepsBack) {
  const FrameLayout layout{2, 3};  // frames 3 and 6 steps back
  EXPECT_EQ(layout.rows(), 3 * task::kObsSize);
  EXPECT_EQ(layout.history_steps(), 7);
  FrameHistory h(layout, 2);
  h.start(1, obs_of(0).data());
  for (int t = 1; t <= 8; ++t) h.push(1, obs_of(static_cast<float>(t)).data());
  std::vector<float> out(static_cast<size_t>(layout.rows()));
  h.features(1, nullptr, out.data());
  EXPECT_EQ(out[0], 8.f);
  EXPECT_EQ(out[task::kObsSize], 5.f);
  EXPECT_EQ(out[2 * task::kObsSize], 2.f);
  // Two steps into an episode, the frames before it are its first observation.
  h.start(0, obs_of(10).data());
  h.push(0, obs_of(11).data());
  h.features(0, nullptr, out.data());
  EXPECT_EQ(out[0], 11.f);
  EXPECT_EQ(out[task::kObsSize], 10.f);
  EXPECT_EQ(out[2 * task::kObsSize], 10.f);

  auto oh = test::unpack(h.save_state());
  FrameHistory back(layout, 2);
  back.load_state(io::Fields(oh.get(), "ck: history"));
  std::vector<float> again(out.size());
  back.features(1, nullptr, again.data());
  EXPECT_EQ(again[task::kObsSize], 5.f);
  FrameHistory other(FrameLayout{1, 3}, 2);
  EXPECT_THROW(other.load_state(io::Fields(oh.get(), "ck: history")), Error);
}

TEST(FrameHistory, LayoutsOutOfRangeAreRefused) {
  EXPECT_THROW((FrameLayout{-1, 1}.validate("student")), UsageError);
  EXPECT_THROW((FrameLayout{201, 1}.validate("student")), UsageError);
  EXPECT_THROW((FrameLayout{2, 0}.validate("student")), UsageError);
  EXPECT_NO_THROW((FrameLayout{0, 1}.validate("student")));
}
