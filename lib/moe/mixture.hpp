// The mixture of experts (the paper's deployment): one expert policy per terrain kind and the selector that names
// the kind from the last window of blind observations. A controller like any other on rollout's runner: each
// selection step it asks the selector, and switches to the named kind's expert when that kind leads the acting
// one's by the probability margin and the acting expert has held for the minimum dwell time; until a whole
// window exists, and whenever the selector's top probability is under the confidence, the default expert acts.
// The oracle mode switches on the true kind under the robot instead (what a perfect selector would do). A switch
// can hand over gradually: over the blend time the action moves linearly from the old expert's to the new one's.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "control/history.hpp"
#include "control/policy.hpp"
#include "selector/selector.hpp"

namespace wh::moe {

struct MixtureOptions {
  double select_every = 0.1;  // s between selections (rounded to control steps)
  double min_dwell = 0.5;     // s an expert acts at least before another may take over
  double margin = 0.0;        // the new kind's probability must exceed the acting one's by this much
  double confidence = 0.0;    // below this top probability the default expert acts (0: never)
  double blend = 0.0;         // s over which a switch hands the action from the old expert to the new (0: at once)
  double smooth = 0.0;        // s: time constant of the probabilities' running average the hand-over reads (0: none)
  std::string default_expert = "flat";
  bool oracle = false;
};

// One expert: the terrain kind it serves and its policy.
struct Expert {
  terrain::Kind kind;
  std::shared_ptr<const control::Policy> policy;
};

using control::parse_expert_spec;

class MixtureController : public control::Controller {
 public:
  // Checks that every selector class has an expert (in selector mode), that every expert was trained with the
  // selector's observation layout, control period, robot and simulator settings, and that the default expert
  // exists; throws Error naming the file. The mixture runs with the default expert's robot and settings.
  MixtureController(std::shared_ptr<const selector::Selector> sel, std::vector<Expert> experts, MixtureOptions o);

  std::unique_ptr<control::Controller> clone() const override;
  io::Map describe() const override;
  void reset() override;
  void act(const float* obs, double t, float* action) override;
  void see_ground(terrain::Kind k) override { ground_ = k; }
  // expert (the acting expert's kind), probs (the selector's last answer, one per class; absent before the
  // first), selected (the most probable class of what the hand-over reads), with smoothing smoothed (that running
  // average); while a switch blends, blend_from (the old expert's kind) and blend_weight (the new expert's share
  // of this step's action).
  void annotate_step(io::Map& r) const override;
  // switches, selections, the first selection's time, steps per expert.
  void annotate_episode(io::Map& r) const override;

 private:
  MixtureController(const MixtureController& other);
  int expert_of(terrain::Kind k) const;  // index into experts_, or -1

  std::shared_ptr<const selector::Selector> selector_;
  std::vector<Expert> experts_;
  MixtureOptions o_;
  int default_ = 0;
  std::vector<int> class_expert_;  // per selector class: its expert
  long long select_steps_ = 1, dwell_steps_ = 0, blend_steps_ = 0;
  float smooth_keep_ = 0.f;  // the running average's share kept at each selection: exp(-selection period / smooth)
  // Per episode.
  std::vector<std::unique_ptr<control::PolicyController>> policies_;
  std::unique_ptr<selector::Classifier> classifier_;
  control::ObsHistory history_;
  std::vector<float> probs_;
  std::vector<float> smoothed_;  // the running average of probs_ (with smoothing)
  std::vector<float> old_action_;  // the old expert's action while a switch blends
  std::vector<long long> expert_steps_;
  terrain::Kind ground_;
  int acting_ = 0, best_class_ = -1, blend_from_ = -1;
  float blend_weight_ = 1.f;
  long long steps_ = 0, held_ = 0, switches_ = 0, selections_ = 0;
  double first_selection_t_ = -1;
};

}  // namespace wh::moe
