// A soft gate over terrain experts (a wheely.gate file, written by ppo-train --gate-expert): the rows it reads, the
// per-robot history they come from, and the file, written and read here. The gate's network reads the current
// observation and `frames` earlier ones, `stride` control steps apart (a short blind history), each through the
// gate's normaliser; the action is the softmax-weighted mix of the frozen experts' mean actions.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "control/policy.hpp"
#include "io/formats.hpp"
#include "nn/mlp.hpp"
#include "nn/normalizer.hpp"

namespace wh::control {

using io::kGateFormat;
inline constexpr int kGateMajor = 1;

// Where the gate's input rows come from.
struct GateLayout {
  int experts = 0;
  int frames = 0;  // earlier observations read besides the current one
  int stride = 1;  // control steps between them
  int feature_rows() const;  // (frames + 1) observations
  int input_rows() const;    // feature rows, then the experts' means
  int history_steps() const { return frames * stride + 1; }
  // Throws UsageError naming `context` for a count or stride out of range.
  void validate(const std::string& context) const;
  io::Map to_map() const;
  static GateLayout from_fields(const io::Fields& f);
};

// The raw observations of a batch of robots over their last history_steps() control steps, and the gate's
// feature rows made from them. Allocation-free once built.
class GateHistory {
 public:
  GateHistory() = default;
  GateHistory(const GateLayout& layout, int robots);
  // A robot's episode starts at obs: every earlier row is this observation (the robot stood still before it).
  void start(int robot, const float* obs);
  // The robot's observation of a new control step.
  void push(int robot, const float* obs);
  // Writes the robot's feature rows: the current observation first, then each earlier frame, normalised when
  // `normalizer` is given.
  void features(int robot, const nn::RunningNormalizer* normalizer, float* out) const;
  // Every robot's rows and place, for checkpoints that resume exactly.
  io::Map save_state() const;
  void load_state(const io::Fields& f);

 private:
  GateLayout layout_;
  int robots_ = 0, steps_ = 0;
  std::vector<float> rows_;  // robots x steps x kObsSize, a ring per robot
  std::vector<int> head_;    // per robot: the slot of its newest row
};

// One expert of a gate: its kind, where it was read from, and the policy file's bytes (embedded in the gate file).
struct GateExpert {
  terrain::Kind kind;
  std::string source;
  std::string bytes;
  std::shared_ptr<const Policy> policy;
};

// Reads "KIND=FILE" experts, each kind once, checking that all share the first one's robot, simulator settings and
// observations; throws UsageError or Error naming the file.
std::vector<GateExpert> load_gate_experts(const std::vector<std::string>& specs);

// Everything a gate file holds that running it needs; read-only once loaded.
struct Gate {
  std::string path;
  Setup setup;  // the first expert's robot and settings, named after the file
  GateLayout layout;
  std::vector<GateExpert> experts;
  bool normalize_obs = true;
  nn::RunningNormalizer normalizer;  // over one observation; applied to every frame
  nn::MlpSpec actor_spec;
  std::vector<float> actor_params;
  std::vector<float> action_std;
};

// The body of a gate file; `training` says how it was made.
io::Map gate_map(const GateLayout& layout, const std::vector<GateExpert>& experts, bool normalize_obs,
                 const nn::RunningNormalizer& normalizer, const nn::Mlp& actor, const std::vector<float>& action_std,
                 const io::Map& training);
// Reads and checks a gate file and its experts; throws Error naming the file and the field.
std::shared_ptr<const Gate> read_gate(const std::string& path);

}  // namespace wh::control
