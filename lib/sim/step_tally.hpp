// What a control step gathers over its physics steps, kept one way for every engine's world (ODE's and MuJoCo's).
#pragma once
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/simulator.hpp"

namespace wh::sim {

// The bodies that touched the ground, the joints' absolute power summed over the physics steps, and the base
// velocity the IMU's acceleration is taken against: what sim::State's body_contact, power and imu_lin_acc are
// made from at the end of a control step.
struct StepTally {
  std::vector<uint8_t> touched;           // per body: touched the ground in one of this control step's physics steps
  double power_sum = 0;                   // sum over the physics steps of sum_j |tau_j qd_j|, W
  int physics_steps = 0;                  // physics steps so far in this control step
  std::array<double, 3> prev_base_vel{};  // the base's velocity (world) at the last sensing, m/s

  // Sized for a robot of `bodies` bodies, none touching.
  void resize(size_t bodies) { touched.assign(bodies, 0); }
  // A control step begins: nothing touched, no power.
  void begin_step() {
    power_sum = 0;
    physics_steps = 0;
    std::fill(touched.begin(), touched.end(), 0);
  }
  // An episode begins: the step's tallies and the state's contact readings cleared, the base at rest.
  void begin_episode(State& s) {
    begin_step();
    std::fill(s.contact_force.begin(), s.contact_force.end(), 0.0);
    s.ground_force = {0, 0, 0};
    s.contacts = s.self_contacts = 0;
    prev_base_vel = {0, 0, 0};
  }
  // One physics step done, its joints' absolute power `power` (W).
  void add_physics_step(double power) {
    power_sum += power;
    ++physics_steps;
  }
  // A push changed the base's velocity by (dvx, dvy): not an acceleration the IMU would see over the step.
  void shift_base_vel(double dvx, double dvy) {
    prev_base_vel[0] += dvx;
    prev_base_vel[1] += dvy;
  }
  // The tallies' part of the state: the touch flags and the mean power over the step (0 before any physics step).
  void write(State& s) const {
    for (size_t i = 0; i < touched.size(); ++i) s.body_contact[i] = touched[i];
    s.power = physics_steps > 0 ? power_sum / physics_steps : 0.0;
  }
};

}  // namespace wh::sim
