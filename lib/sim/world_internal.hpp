// What the World's source files (world*.cpp) share about ODE: not part of the simulator's interface.
#pragma once
#include <array>
#include <cstddef>

#include <ode/ode.h>

namespace wh::sim {

inline constexpr size_t kContactCapacity = 1024;

static_assert(sizeof(dJointFeedback) == 16 * sizeof(double), "dJointFeedback layout");
static_assert(sizeof(dTriIndex) == sizeof(int), "trimesh index size");

// The World keeps ODE's joint feedback in plain arrays of 16 doubles (the static_assert above says they agree).
inline dJointFeedback* as_feedback(std::array<double, 16>& a) { return reinterpret_cast<dJointFeedback*>(a.data()); }

// The component of an ODE force or torque along an axis.
inline double dot3(const dReal* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace wh::sim
