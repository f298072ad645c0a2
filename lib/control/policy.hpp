// A trained policy (a wheely.policy file, written by ppo-train) as a controller: the robot from the URDF text the
// file embeds, the simulator and task settings it was trained with, its observation normaliser and the actor
// network; it acts with the Gaussian's mean (the deterministic policy), one environment or a batch at a time. A
// student policy (ppo-train --student-frames) also reads a short history of its observations through a 1-D
// convolution (nn/conv_mlp); it keeps that history itself, one robot per controller.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "control/controller.hpp"
#include "control/frame_history.hpp"
#include "io/formats.hpp"
#include "nn/conv_mlp.hpp"
#include "nn/mlp.hpp"
#include "nn/normalizer.hpp"

namespace wh::control {

using io::kPolicyFormat;
inline constexpr int kPolicyMajor = 1;

// Everything a policy file holds that running it needs; read-only once loaded and shared by every thread.
struct Policy {
  std::string path;
  Setup setup;  // name: the file's name without its directory and extension
  std::string urdf;
  std::string robot_file;  // the robot file's text it was trained with; empty for a bare URDF
  bool normalize_obs = true;
  nn::RunningNormalizer normalizer;
  nn::MlpSpec actor_spec;  // a student's: its head
  std::vector<float> actor_params;
  std::vector<float> action_std;
  std::string trained_on;  // training.terrain, when the file says
  // A student's history and whole network (the convolution's parameters, then the head's).
  bool student = false;
  FrameLayout history;
  nn::ConvMlpSpec student_spec;
  std::vector<float> student_params;
};

// Writes the fields every policy and gate file holds of what it runs with: the robot (its name, URDF text and,
// when it came through one, its robot file's text), the simulator and task settings, and the observation and
// action names of this version.
void put_setup(io::Map& m, const std::string& robot_name, const std::string& urdf, const sim::SimConfig& sim,
               const task::TaskConfig& task, const std::string& robot_file = "");
// The body of a wheely.policy file, as read_policy reads it: the setup, the normaliser, the actor (a student's: its
// history, its convolution, and its head as the actor), the action std and how it was made (`training`).
io::Map policy_map(const std::string& robot_name, const std::string& urdf, const sim::SimConfig& sim,
                   const task::TaskConfig& task, bool normalize_obs, const nn::RunningNormalizer& normalizer,
                   const nn::Mlp& actor, const std::vector<float>& action_std, const io::Map& training,
                   const nn::ConvMlp* student = nullptr, const FrameLayout& history = {},
                   const std::string& robot_file = "");

// Reads and checks a policy file: its format, the 52 observation and 16 action names of this version, a network
// of 52 inputs and 16 outputs, a 52-wide normaliser. Throws Error naming the file and the field.
std::shared_ptr<const Policy> read_policy(const std::string& path);
// The same from a policy file's bytes (a gate file embeds its experts'); `name` stands for the file in messages
// and names the policy, `base_dir` is where the URDF's relative mesh paths start.
std::shared_ptr<const Policy> read_policy_bytes(const std::string& bytes, const std::string& name,
                                                const std::string& base_dir);

// "stairs-up=FILE" as the kind and the file; throws UsageError naming the expert option.
std::pair<terrain::Kind, std::string> parse_expert_spec(const std::string& spec);
// Throws Error naming p's file unless p runs with base's robot, simulator settings and observations, so that
// either may act on the other's observations (the experts of a mixture or a gate).
void check_same_setup(const Policy& p, const Policy& base, const std::string& base_role);

class PolicyController : public Controller {
 public:
  // max_batch: the most environments one act_batch call serves (its buffers are sized once here).
  explicit PolicyController(std::shared_ptr<const Policy> policy, int max_batch = 1);

  std::unique_ptr<Controller> clone() const override;
  io::Map describe() const override;
  void reset() override { steps_ = 0; }
  void act(const float* obs, double t, float* action) override;
  // Actions for `count` environments at once: obs is count x kObsSize, actions count x kActionSize (row-major:
  // one environment after another). Allocation-free for count <= max_batch. A student's history is one robot's:
  // it takes count 1 only.
  void act_batch(const float* obs, int count, float* actions);
  const Policy& policy() const { return *policy_; }

 private:
  std::shared_ptr<const Policy> policy_;
  int max_batch_ = 1;
  nn::Mlp actor_;
  nn::Matrix input_;
  nn::ConvMlp student_;   // a student's network
  FrameHistory history_;  // and its robot's history
  long long steps_ = 0;   // control steps since reset()
};

}  // namespace wh::control
