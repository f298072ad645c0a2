// Shared by the robot tests: where the test data and our Wheely live, the Wheely's masses, a body by name.
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "robot/model.hpp"

namespace robot_test {

inline const std::string kData = WHEELY_TEST_DATA;
inline const std::string kOurs = std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf";

// Total masses from ../shared/reference/wheely-robot.md.
inline constexpr double kBaseMass = 1.052, kHipMass = 0.009, kUpperMass = 0.376, kLowerMass = 0.058,
                        kWheelMass = 0.037;
inline constexpr double kTotalMass = kBaseMass + 4 * (kHipMass + kUpperMass + kLowerMass + kWheelMass);

// The body holding a link (by body or merged link name); fails the test if there is none.
inline const wh::robot::Body& body_named(const wh::robot::Model& m, const std::string& name) {
  int i = m.body_index(name);
  EXPECT_GE(i, 0) << name;
  return m.bodies.at(i < 0 ? 0 : i);
}

}  // namespace robot_test
