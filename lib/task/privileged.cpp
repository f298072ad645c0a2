// The privileged values of an asymmetric critic, from the simulator's true state and the terrain's geometry.
#include "task/privileged.hpp"

#include <cmath>

#include "task/goal_env.hpp"

namespace wh::task {

namespace {
// The ground's height at (x, y) over the world's pieces; NaN off every piece.
double ground_height(const std::vector<const terrain::Piece*>& world, double x, double y) {
  return terrain::piece_under(world, x, y).height_at(x, y);
}
}  // namespace

void write_privileged(const sim::Simulator& sim, const std::vector<const terrain::Piece*>& world, float* out) {
  const sim::State& st = sim.state();
  const double x = st.base_pos[0], y = st.base_pos[1], z = st.base_pos[2];
  const terrain::Piece& here = terrain::piece_under(world, x, y);
  for (int k = 0; k < terrain::kKindCount; ++k) out[kPrivKind + k] = 0.f;
  const int kind = terrain::kind_index(terrain::kind_at(here, x));
  if (kind >= 0) out[kPrivKind + kind] = 1.f;
  for (int k = 0; k < 3; ++k) out[kPrivLinVel + k] = static_cast<float>(st.base_lin_vel_body[static_cast<size_t>(k)]);
  const double yaw = yaw_of(st.base_quat), c = std::cos(yaw), s = std::sin(yaw);
  double under = here.height_at(x, y);
  if (!std::isfinite(under)) under = z;
  for (int k = 0; k < kPrivHeightPoints; ++k) {
    const double d = privileged_height_offset(k);
    double h = ground_height(world, x + d * c, y + d * s);
    if (!std::isfinite(h)) h = under;
    out[kPrivHeights + k] = static_cast<float>(h - z);
  }
  const sim::ActuatorErrors& e = sim.actuator_errors();
  double strength = 1;
  if (!e.strength.empty()) {
    strength = 0;
    for (double v : e.strength) strength += v;
    strength /= static_cast<double>(e.strength.size());
  }
  out[kPrivFriction] = static_cast<float>(sim.friction());
  out[kPrivAddedMass] = static_cast<float>(sim.added_base_mass());
  out[kPrivStrength] = static_cast<float>(strength);
  out[kPrivDelay] = static_cast<float>(e.delay_steps * sim.config().dt);
  out[kPrivLag] = static_cast<float>(e.lag);
}

}  // namespace wh::task
