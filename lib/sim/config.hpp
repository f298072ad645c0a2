// Every setting of the simulator, with the defaults the physics validation was run at (docs/physics.md).
#pragma once
#include <string>

namespace wh::sim {

// QuickStep: iterative (SOR) LCP, fast. WorldStep: exact (Dantzig) LCP, about 1.7 times the cost.
// Auto: WorldStep (QuickStep does not converge on this robot at 20 iterations: see docs/physics.md).
enum class Solver { Auto, QuickStep, WorldStep };
const char* solver_name(Solver s);
Solver parse_solver(const std::string& s);  // "auto", "quickstep", "worldstep"; UsageError otherwise

struct SimConfig {
  // Time
  double dt = 0.005;    // physics step, s
  int decimation = 4;   // physics steps per control step (control at 1 / (dt * decimation) = 50 Hz)
  double gravity = 9.81;

  // Solver
  Solver solver = Solver::Auto;
  int quickstep_iterations = 20;
  double quickstep_sor = 1.3;
  double erp = 0.2;   // joint error reduction
  double cfm = 1e-9;  // joint constraint force mixing

  // Contacts
  double friction = 1.0;             // ground Coulomb coefficient (validated 0.25 to 1.25)
  double wheel_roll_friction = 1.0;  // wheel contacts: friction along the rolling direction, times `friction`
  double wheel_side_friction = 1.0;  // wheel contacts: friction along the wheel axis, times `friction`
  double contact_erp = 0.2;
  double contact_cfm = 1e-5;
  double contact_layer = 0.001;       // penetration allowed before correction, m
  double contact_max_correcting_vel = 1.0;  // m/s; caps how fast penetration is pushed out
  int max_contacts_per_pair = 4;
  double contact_merge_distance = 0.01;  // contacts of one pair closer than this (same normal) merge; 0: never
  bool wheel_face_contacts = true;   // a cylinder over a box's top face collides with that face's plane (exact there)
  bool self_collision = true;         // links that share a joint never collide; this switches the rest
  double floor_depth = 2.0;           // a safety plane this far below the lowest terrain point; <= 0: none

  // Control (the authors' law: legs tau = Kp (q* - q) - Kd qdot, q* = q0 + scale a;
  // wheels tau = Kp (w* - qdot) - Kd (qdot - qdot_prev) / dt, w* = scale a; clipped to the URDF effort)
  double leg_kp = 20, leg_kd = 0.5, leg_action_scale = 0.25;
  double wheel_kp = 20, wheel_kd = 0.5, wheel_action_scale = 0.25;
  double action_clip = 100;       // |a| is clipped to this before scaling
  bool urdf_damping = false;      // add each joint's URDF <dynamics damping> (Isaac Gym's effort mode ignores it)
  bool velocity_limits = true;    // motors never drive a joint past its URDF velocity limit (as PhysX enforces it)
  // A joint held at its velocity limit last step that reads up to this fraction under it is held again (checked
  // after the step; ODE reads the rate about the end-of-step axis, a hair under the held one). 0: never.
  double held_read_tolerance = 1e-3;
  bool unbounded_motors = true;   // solve motors far from their effort as unbounded rows (same result, faster)
  bool sparse_lcp = true;         // dWorldStep's LCP by our sparse driver (lib/sim/ode_lcp); false: libode's Dantzig

  // Spawn
  double spawn_height = 0.375;    // base frame above the ground point, m (as the authors)

  // Blow-up detection: any body faster than these, or any non-finite value, flags the episode
  double max_linear_speed = 50;    // m/s
  double max_angular_speed = 1000; // rad/s

  bool profile = false;             // time the phases of each physics step (World::timing)

  double control_dt() const { return dt * decimation; }
  // Throws UsageError naming the first setting out of range.
  void validate() const;
};

}  // namespace wh::sim
