// Poses between Eigen and ODE: rotations as ODE's row-major 3x4 dMatrix3, and placing a body at rest.
#pragma once
#include <Eigen/Core>
#include <ode/ode.h>

#include "robot/model.hpp"

namespace wh::sim {

// R (3x4, the fourth column unused) from a rotation matrix.
inline void to_ode_rotation(const Eigen::Matrix3d& m, dMatrix3 R) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R[4 * r + c] = m(r, c);
    R[4 * r + 3] = 0;
  }
}

// The rotation matrix of an ODE 3x4 R.
inline Eigen::Matrix3d from_ode_rotation(const dReal* R) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R[4 * r + c];
  return m;
}

// Puts body b's link frame at `link` (its centre of mass at link * com), at rest, with no pending force.
void set_body_pose(dBodyID b, const robot::Transform& link, const robot::Vec3& com);

}  // namespace wh::sim
