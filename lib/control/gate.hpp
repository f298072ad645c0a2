// A soft gate over terrain experts (a wheely.gate file, written by ppo-train --gate-expert): the rows it reads, the
// per-robot history they come from, and the file, written and read here. The gate's network reads the current
// observation and `frames` earlier ones, `stride` control steps apart (a short blind history), each through the
// gate's normaliser; the action is the softmax-weighted mix of the frozen experts' mean actions.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "control/frame_history.hpp"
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
  FrameLayout history() const { return {frames, stride}; }
  int feature_rows() const { return history().rows(); }
  int input_rows() const;  // feature rows, then the experts' means
  // Throws UsageError naming `context` for a count or stride out of range.
  void validate(const std::string& context) const;
  io::Map to_map() const;
  static GateLayout from_fields(const io::Fields& f);
};

// One expert of a gate: its kind, where it was read from, and the policy file's bytes (embedded in the gate file).
struct GateExpert {
  terrain::Kind kind;
  std::string source;
  std::string bytes;
  std::shared_ptr<const Policy> policy;
};

// Reads "KIND=FILE" experts (a gate's, or a student's teachers), each kind once, checking that all share the first
// one's robot, simulator settings and observations; throws UsageError naming `flag`, or Error naming the file.
std::vector<GateExpert> load_gate_experts(const std::vector<std::string>& specs, const char* flag = "gate-expert");

// `experts` with each of `replacements` put in place of the expert of its kind (the gate keeps its order); throws
// UsageError naming `flag` for a kind `experts` lacks, Error naming the file unless it runs as the first expert.
std::vector<GateExpert> replace_gate_experts(std::vector<GateExpert> experts, std::vector<GateExpert> replacements,
                                             const char* flag = "gate-expert");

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
// An expert's policy file as it was, with its actor replaced by `actor` (trained under a gate) and `fine_tuned`
// (how) added to its `training` record: the bytes a gate file embeds for an expert it trained.
std::string fine_tuned_expert_bytes(const GateExpert& expert, const nn::Mlp& actor, const io::Map& fine_tuned);
// Reads and checks a gate file and its experts; throws Error naming the file and the field.
std::shared_ptr<const Gate> read_gate(const std::string& path);

}  // namespace wh::control
