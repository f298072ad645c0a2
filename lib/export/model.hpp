// A controller's arithmetic as plain arrays, what the ONNX and C writers write out: which raw observations of the
// window it reads, its normaliser as float32 shift and scale, its networks' shapes and parameters, the softmax
// that weighs experts or classes, and how the simulator turns its action into joint targets. Built from a policy,
// a student, a gate with its experts, or a selector, with the very float32 values their controllers compute with.
#pragma once
#include <string>
#include <vector>

#include "control/gate.hpp"
#include "control/policy.hpp"
#include "nn/conv1d.hpp"
#include "nn/mlp.hpp"
#include "selector/selector.hpp"

namespace wh::exporter {

enum class ModelKind { policy, student, gate, selector };
// "policy", "student", "gate", "selector".
std::string kind_name(ModelKind k);

// clip((x - shift) * scale, -clip, clip) per element, as nn::RunningNormalizer::normalize computes it.
struct Normalization {
  bool applied = false;  // false: the raw observation
  std::vector<float> shift, scale;
  float clip = 0;
};

// An MLP: its shape and parameters as nn::Mlp holds them (per layer the weights, out x in column-major, then the
// biases); the hidden layers activated, the output linear.
struct Dense {
  nn::MlpSpec spec;
  std::vector<float> params;
  // Layer l's inputs and outputs, and where its weights and biases start in params.
  int layer_inputs(size_t l) const;
  int layer_outputs(size_t l) const;
  size_t weight_offset(size_t l) const;
  size_t bias_offset(size_t l) const { return weight_offset(l) + static_cast<size_t>(layer_inputs(l)) * layer_outputs(l); }
  size_t layers() const { return spec.hidden.size() + 1; }
};

// A 1-D convolution over the rows read (time, oldest or current first as the kind has it), then its activation.
struct Convolution {
  nn::Conv1dSpec spec;        // channels: one observation; steps: the rows read
  std::vector<float> params;  // weights out x kernel x channels, column-major, then biases (nn::Conv1d's)
  nn::Activation activation = nn::Activation::elu;
};

// One expert of a gate: a plain policy acting on the current observation.
struct ExpertNet {
  std::string kind;
  Normalization norm;
  Dense net;
};

struct Model {
  ModelKind kind = ModelKind::policy;
  std::string source;  // the file it was read from
  int obs_size = 0;
  // The caller keeps the `history` raw observations before the current one, oldest first; the window is those
  // then the current one (history + 1 rows), and the network reads the window's rows `rows`, in this order.
  int history = 0;
  std::vector<int> rows;
  Normalization norm;  // applied to every row read
  // student: the convolution over the rows read (the current one first), its features time-major into `net`
  // after the current row. selector (conv): over the rows (oldest first), pooled per channel over time into the
  // mean, the maximum and the mean of the newest `recent` steps, into `net`.
  bool has_conv = false;
  Convolution conv;
  int recent = 0;
  Dense net;  // policy: the actor; student: the head; gate: the gate over the rows; selector: the classifier
  std::vector<ExpertNet> experts;    // gate: the experts its softmax weighs
  std::vector<std::string> classes;  // selector: its classes; gate: its experts' kinds
  // The action as the simulator applies it (sim::World::set_action): clipped to +-action_clip, then
  // target_offset + target_scale x action, per joint (legs: rad; wheels: rad/s).
  float action_clip = 0;
  std::vector<float> target_scale, target_offset;
  std::vector<std::string> joint_names;
  std::vector<bool> velocity_control;
  double control_dt = 0;  // s between control steps

  int action_size() const { return static_cast<int>(target_scale.size()); }
  // The network's outputs: the action's 16 values, or the selector's classes.
  int outputs() const { return kind == ModelKind::selector ? static_cast<int>(classes.size()) : action_size(); }
};

// The model of a policy or a student (control::read_policy).
Model from_policy(const control::Policy& p);
// The model of a gate and its experts (control::read_gate).
Model from_gate(const control::Gate& g);
// The model of a selector (selector::read_selector): its input window, subsampled rows and network.
Model from_selector(const selector::Selector& s);

}  // namespace wh::exporter
