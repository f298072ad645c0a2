// The observation's layout (lib/task/observation): 52 elements in a fixed order named after Wheely's joints, the
// scales and clip of the task settings, its record round trip and the first difference between two layouts.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

#include <msgpack.hpp>

#include "core/error.hpp"
#include "io/record.hpp"
#include "task/config.hpp"
#include "task/observation.hpp"

using namespace wh;
using namespace wh::task;

namespace {

ObsLayout round_trip(const ObsLayout& l) {
  const std::string bytes = to_map(l).bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  return obs_layout_from_fields(io::Fields(oh.get(), "hdr: observation_layout"));
}

}  // namespace

TEST(TaskObservation, SizesAndTheOrderOfTheElements) {
  static_assert(kObsSize == 3 + 3 + kLegJoints + kActionSize + kActionSize + 2);
  // The offsets are the format policies were trained on: these numbers may never change.
  static_assert(kObsAngVel == 0 && kObsGravity == 3 && kObsDofPos == 6 && kObsDofVel == 18 && kObsLastAction == 34 &&
                kObsReached == 50 && kObsHeadingError == 51 && kObsSize == 52);
  EXPECT_EQ(kActionSize, 16);
  EXPECT_EQ(kLegJoints, 12);
  const auto& n = observation_names();
  EXPECT_STREQ(n[kObsAngVel], "ang_vel_x");
  EXPECT_STREQ(n[kObsAngVel + 2], "ang_vel_z");
  EXPECT_STREQ(n[kObsGravity], "gravity_x");
  EXPECT_STREQ(n[kObsGravity + 2], "gravity_z");
  EXPECT_STREQ(n[kObsDofPos], "dof_pos_FL_HU");  // leg positions: 12, from the front left hip
  EXPECT_STREQ(n[kObsDofPos + 11], "dof_pos_BR_K");
  EXPECT_STREQ(n[kObsDofVel], "dof_vel_FL_HU");  // velocities: all 16 joints, wheels last
  EXPECT_STREQ(n[kObsDofVel + 12], "dof_vel_FL_W");
  EXPECT_STREQ(n[kObsDofVel + 15], "dof_vel_BR_W");
  EXPECT_STREQ(n[kObsLastAction], "last_action_FL_HU");
  EXPECT_STREQ(n[kObsLastAction + 15], "last_action_BR_W");
  EXPECT_STREQ(n[kObsReached], "cmd_reached");
  EXPECT_STREQ(n[kObsHeadingError], "cmd_heading_error");
  std::set<std::string> unique(n.begin(), n.end());
  EXPECT_EQ(unique.size(), static_cast<size_t>(kObsSize));
}

TEST(TaskObservation, LayoutTakesTheTaskSettingsAndRoundTrips) {
  TaskConfig c;
  c.obs_scale_dof_vel = 0.1;
  c.obs_clip = 5;
  const ObsLayout l = observation_layout(c);
  ASSERT_EQ(l.names.size(), static_cast<size_t>(kObsSize));
  EXPECT_EQ(l.names[kObsHeadingError], "cmd_heading_error");
  EXPECT_EQ(l.scale_ang_vel, 0.25);
  EXPECT_EQ(l.scale_gravity, 1.0);
  EXPECT_EQ(l.scale_dof_pos, 1.0);
  EXPECT_EQ(l.scale_dof_vel, 0.1);
  EXPECT_EQ(l.scale_heading, 1.0);
  EXPECT_EQ(l.clip, 5);
  EXPECT_EQ(round_trip(l), l);
  EXPECT_EQ(layout_difference(l, l), "");
}

TEST(TaskObservation, TheFirstDifferenceInWords) {
  const ObsLayout ours = observation_layout(TaskConfig{});
  ObsLayout other = ours;
  other.names.pop_back();
  EXPECT_EQ(layout_difference(other, ours), "51 observations against 52");
  other = ours;
  std::swap(other.names[3], other.names[4]);
  EXPECT_EQ(layout_difference(other, ours), "observation 3 is gravity_y against gravity_x");
  other = ours;
  other.scale_dof_vel = 0.1;
  other.clip = 5;  // only the first difference is named
  EXPECT_EQ(layout_difference(other, ours), "observation scale dof_vel 0.1 against 0.05");
  other = ours;
  other.clip = 5;
  EXPECT_EQ(layout_difference(other, ours), "observation clip 5 against 100");
}

TEST(TaskObservation, BadLayoutRecordsNameTheField) {
  io::Map m;
  m.put("names", 3).put("clip", 1.0);
  std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  try {
    obs_layout_from_fields(io::Fields(oh.get(), "p.policy: observation_layout"));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "p.policy: observation_layout: field 'names': expected an array of observation names");
  }
  io::Map scales;
  scales.put("ang_vel", 0.25);
  io::Map n;
  n.put("names", std::vector<std::string>{"a"}).put("scales", scales).put("clip", 1.0);
  bytes = n.bytes();
  oh = msgpack::unpack(bytes.data(), bytes.size());
  try {
    obs_layout_from_fields(io::Fields(oh.get(), "p.policy: observation_layout"));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "p.policy: observation_layout: scales: field 'gravity': expected to be present");
  }
}
