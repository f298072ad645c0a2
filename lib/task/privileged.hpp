// What a critic may read that the robot cannot sense (an asymmetric actor-critic, ppo-train --privileged-critic):
// the kind of ground under the base, the ground's height ahead along the heading, the base's true velocity and
// this episode's physical errors. Training only: the actor never reads it, so a policy's file stays blind.
#pragma once
#include <vector>

#include "sim/simulator.hpp"
#include "terrain/terrain.hpp"

namespace wh::task {

inline constexpr int kPrivHeightPoints = 8;  // ground heights from 0.2 m behind the base to 1.2 m ahead, 0.2 m apart
// Where each part starts, in order.
inline constexpr int kPrivKind = 0;                                     // kKindCount: one-hot kind under the base
inline constexpr int kPrivLinVel = kPrivKind + terrain::kKindCount;     // 3: base linear velocity, base frame, m/s
inline constexpr int kPrivHeights = kPrivLinVel + 3;                    // ground height minus the base's, m
inline constexpr int kPrivFriction = kPrivHeights + kPrivHeightPoints;  // 1: the ground's friction coefficient
inline constexpr int kPrivAddedMass = kPrivFriction + 1;                // 1: mass added to the base, kg
inline constexpr int kPrivStrength = kPrivAddedMass + 1;                // 1: the motors' mean strength factor
inline constexpr int kPrivDelay = kPrivStrength + 1;                    // 1: action latency, s
inline constexpr int kPrivLag = kPrivDelay + 1;                         // 1: the targets' lag blend, 0-1
inline constexpr int kPrivilegedSize = kPrivLag + 1;                    // 23

// Distance along the heading of height point k, m (negative: behind).
inline double privileged_height_offset(int k) { return -0.2 + 0.2 * k; }

// The privileged values (kPrivilegedSize floats) of a robot in `sim` on the world of pieces `world` (the tile's).
// A height point off every piece reads as the ground under the base.
void write_privileged(const sim::Simulator& sim, const std::vector<const terrain::Piece*>& world, float* out);

}  // namespace wh::task
