// ppo-train's job: a whole training run (warm start or resume, the log, checkpoints, stopping on SIGINT/SIGTERM,
// the policy file), over one process or several. The program parses its flags into TrainingRunOptions.
#pragma once
#include <string>
#include <vector>

#include "core/comm.hpp"
#include "io/record.hpp"
#include "rl/actor_critic.hpp"
#include "rl/ppo.hpp"
#include "rl/trainer.hpp"
#include "sim/config.hpp"
#include "task/config.hpp"

namespace wh::rl {

struct TrainingRunOptions {
  std::vector<std::string> terrains;  // terrain grids, one per kind ("-": stdin, once)
  std::string robot;                  // URDF
  std::string output;                 // policy file, written atomically at the end
  std::string log;                    // training log stream; empty: none
  bool json = false;                  // the log as JSON Lines
  std::string checkpoint;             // written every checkpoint_every iterations and on a signal; empty: none
  int checkpoint_every = 50;
  std::string resume;                 // a checkpoint to continue from
  std::string init_policy;            // a policy to start the actor from (fine-tuning)
  std::vector<std::string> gate_experts;  // "KIND=POLICY": train a soft gate over these experts (a wheely.gate)
  std::string init_gate;                  // or go on from a gate file: its network, std, normaliser and experts
  std::vector<std::string> distill_experts;  // "KIND=POLICY": teachers of a student (with train.student)
  std::string distill_gate;                  // or a gate file as the student's teacher
  int iterations = 300;               // in total, counting a resumed run's
  TrainOptions train;
  PpoConfig ppo;
  ActorCriticSpec net;
  sim::SimConfig sim;
  task::TaskConfig task;
};

// Run the training; `program` names the messages, `producer` ("ppo-train 0.1.0") and `args` go into the files'
// headers. The lead rank (0) writes the files and the progress lines. Returns 0, or 128 + the stopping signal.
int run_training(const TrainingRunOptions& options, const std::string& program, const std::string& producer,
                 const io::Map& args, Comm& comm);

}  // namespace wh::rl
