// MuJoCo's own modelling settings (rollout --mujoco KEY=VALUE,...): plain data, known to every build, so that a
// build without MuJoCo parses and refuses them as one with it does.
#pragma once
#include <string>

namespace wh::sim {

// MuJoCo's own modelling choices, where ODE has none to copy (docs/sim2sim.md): MuJoCo's defaults but for the
// contact time constant, two physics steps (MuJoCo's stiffest stable one; its default 0.02 s lets Wheely sink
// 2.4 cm and rebound on landing, where ODE's contact is near-rigid). Each one a candidate cause when the engines
// disagree, settable from the command line as KEY=VALUE,... (parse_mujoco_settings).
struct MujocoSettings {
  double solref_time = 0.01, solref_damping = 1.0;  // contact softness: time constant (s) and damping ratio
  double solimp_min = 0.9, solimp_max = 0.95, solimp_width = 0.001;  // contact impedance and its transition, m
  int condim = 3;              // 3: sliding friction only (as ODE); 4 adds torsional, 6 rolling friction
  double torsional_friction = 0.005, rolling_friction = 0.0001;  // used with condim 4 and 6
  double wheel_friction = 1.0;  // wheel geoms' friction, times the ground's
  bool elliptic = false;        // elliptic friction cones instead of pyramids (ODE: pyramids)
  double armature = 0;          // rotor inertia added to every driven joint, kg m^2 (ODE: none)
  double damping = 0;           // viscous damping added to every driven joint, N m s/rad (ODE: none)
  double limit_solref_time = 0.02;  // joint limits' softness, s
  bool pd_damper = false;       // the legs' PD rows as MuJoCo joint damping, not armature (docs/sim2sim.md)
  int iterations = 100;         // Newton iterations a step
  int noslip_iterations = 0;    // MuJoCo's no-slip post-pass (0: off)
};
// "KEY=VALUE,KEY=VALUE" over the fields above (solref-time, condim, armature, ...); BadValue for setting `key`.
MujocoSettings parse_mujoco_settings(const std::string& text, const std::string& key = "mujoco");
// The settings that differ from the defaults, as KEY=VALUE,... ("" when none): what a stream header records.
std::string mujoco_settings_text(const MujocoSettings& s);

}  // namespace wh::sim
