// A soft gate's weights by the true kind under the robot (moe-run --gate streams): which experts it leans on where,
// and how spread its weights are (their entropy), so a gate that collapses to uniform or to one expert shows.
#pragma once
#include <string>
#include <vector>

#include "io/record.hpp"
#include "metrics/table.hpp"

namespace wh::metrics {

// One step record's gate fields.
struct GateStep {
  std::string controller;
  std::string truth;           // terrain_kind
  std::vector<float> weights;  // one per expert
};
// Throws Error naming the record when it lacks the gate's fields or has `experts` weights of another count.
GateStep gate_step_from_record(const io::Fields& f, const std::string& controller, size_t experts);

// Per controller and true kind (in the seven kinds' order): steps, top_is_truth (share of steps whose heaviest
// expert is the true kind's), entropy (mean, nats; log K is uniform), then the mean weight of every expert
// (columns w_KIND, in `experts`' order).
Table gate_table(const std::vector<GateStep>& steps, const std::vector<std::string>& experts);

}  // namespace wh::metrics
