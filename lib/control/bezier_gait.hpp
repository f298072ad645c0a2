// The open-loop Bezier-curve walking gait Wheely used before the paper (sections IV.A and IV.D: 5 cm steps,
// 0.093 m/s): a trot, each wheel centre swinging forward along a cubic Bezier curve in its leg's sagittal plane and
// sliding back along a straight stance line, joint targets from planar two-link inverse kinematics, wheels held
// still. The only feedback is the task's heading command: the two sides' step lengths differ to turn toward the
// goal (the robot spawns off the goal's line, so a straight walk could never reach a 0.1 m circle).
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "control/controller.hpp"
#include "control/leg.hpp"

namespace wh::control {

struct GaitConfig {
  // Defaults: the paper's 5 cm steps, with the period set so that the measured speed on flat ground is the paper's
  // 0.093 m/s (docs/figures.md); height, stance and duty chosen for the highest stairs this gait climbs here.
  double step_length = 0.05;   // m: each wheel centre's travel per stance, relative to its hip
  double step_height = 0.08;   // m: swing apex above the stance line
  double overshoot = 0.02;     // m: the swing first draws the wheel back this far (freeing it from a riser it
                               // touches) and reaches this far past its landing point before setting it down
  double period = 1.03;        // s: one gait cycle (each diagonal pair swings once)
  double duty = 0.8;           // fraction of the cycle a leg is in stance (> 0.5: all four down between swings)
  double stance_height = 0.16; // m: wheel centre below the HL joint in stance; < 0: the default pose's (0.10)
  double settle_time = 0.5;    // s: stand still after the spawn drop before stepping
  double ramp_time = 1.0;      // s: step length grows from 0 over this time, so the first steps are gentle
  double steer_gain = 2.0;     // per rad of heading error: the fraction by which one side's steps shorten
  // Throws UsageError naming the first setting out of range.
  void validate() const;
};

inline constexpr int kSwingPoints = 7;
using SwingCurve = std::array<std::array<double, 2>, kSwingPoints>;
// A Bezier curve in a plane: the point at s in [0, 1] (de Casteljau).
std::array<double, 2> bezier(const SwingCurve& control, double s);
// The swing's control points (forward, up) for step length L, apex height H and overshoot r: from (-L/2, 0)
// back to -L/2 - r while rising, over the top, out to L/2 + r and down to (L/2, 0); symmetric, so the apex,
// exactly H, is at s = 1/2.
SwingCurve swing_curve(double length, double height, double overshoot);

// The wheel centre's offset from its nominal stance point in the leg plane (forward, up) at gait phase
// phase in [0, 1) for a step length L: stance (phase < duty) straight back from +L/2 to -L/2, then the swing
// along the Bezier curve from -L/2 to +L/2 whose apex is `height` above the stance line.
std::array<double, 2> foot_offset(double phase, double length, double height, double overshoot, double duty);

class BezierGait : public Controller {
 public:
  // Measures the legs of `model` and uses its default pose as the nominal stance; sim and task settings as given.
  BezierGait(Setup setup, GaitConfig config = {});

  std::unique_ptr<Controller> clone() const override;
  io::Map describe() const override;
  void reset() override {}
  void act(const float* obs, double t, float* action) override;

  const GaitConfig& config() const { return cfg_; }
  const LegKinematics& leg(int i) const { return legs_[static_cast<size_t>(i)]; }
  // Joint targets (task::kActionSize: leg positions, then wheel speeds) at time t for a turn command in [-1, 1]
  // (positive: turn left, the left side's steps shorten).
  void targets(double t, double turn, double* q) const;
  // Phase of leg i at time t: the diagonal pairs FL+BR and FR+BL are half a cycle apart.
  double phase(int leg, double t) const;
  // Nominal stance point of leg i (wheel centre in its leg frame F: forward x, up z).
  std::array<double, 2> nominal(int leg) const { return nominal_[static_cast<size_t>(leg)]; }

 private:
  GaitConfig cfg_;
  std::vector<LegKinematics> legs_;
  std::array<std::array<double, 2>, kLegCount> nominal_{};
  std::array<double, 16> default_pos_{};
  std::array<double, 16> q_{};
};

}  // namespace wh::control
