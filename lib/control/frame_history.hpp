// A short blind history of observations, per robot: the current observation and `frames` earlier ones, `stride`
// control steps apart, as the rows a network reads (each frame through its normaliser, the current one first).
// The input of a gate (control/gate) and of a student policy (control/policy); kept in checkpoints.
#pragma once
#include <string>
#include <vector>

#include "io/record.hpp"
#include "nn/normalizer.hpp"

namespace wh::control {

// Which earlier observations the rows hold.
struct FrameLayout {
  int frames = 0;  // earlier observations read besides the current one
  int stride = 1;  // control steps between them
  int rows() const;  // (frames + 1) observations
  int history_steps() const { return frames * stride + 1; }
  // Throws UsageError naming `context` for a count or stride out of range.
  void validate(const std::string& context) const;
  io::Map to_map() const;
  // Reads "frames" and "stride" from a record; errors name the record and field.
  static FrameLayout from_fields(const io::Fields& f);
  bool operator==(const FrameLayout&) const = default;
};

// The raw observations of a batch of robots over their last history_steps() control steps, and the feature rows
// made from them. Allocation-free once built.
class FrameHistory {
 public:
  FrameHistory() = default;
  FrameHistory(const FrameLayout& layout, int robots);
  const FrameLayout& layout() const { return layout_; }
  // A robot's episode starts at obs: every earlier row is this observation (the robot stood still before it).
  void start(int robot, const float* obs);
  // The robot's observation of a new control step.
  void push(int robot, const float* obs);
  // Writes the robot's rows: the current observation first, then each earlier frame, normalised when
  // `normalizer` is given.
  void features(int robot, const nn::RunningNormalizer* normalizer, float* out) const;
  // Every robot's rows and place, for checkpoints that resume exactly.
  io::Map save_state() const;
  void load_state(const io::Fields& f);

 private:
  FrameLayout layout_;
  int robots_ = 0, steps_ = 0;
  std::vector<float> rows_;  // robots x steps x kObsSize, a ring per robot
  std::vector<int> head_;    // per robot: the slot of its newest row
};

}  // namespace wh::control
