// Selection figures of a mixture's steps (moe-run streams): how often the acting expert is the true kind's, how
// long after a change of terrain the right expert takes over, how often the mixture switches.
#pragma once
#include <string>
#include <vector>

#include "io/record.hpp"
#include "metrics/table.hpp"

namespace wh::metrics {

// One step record's selection fields: the kind under the robot after the step and the expert that acted in it.
struct SelectionStep {
  std::string controller;
  long long episode = 0;
  double t = 0;
  std::string truth;   // terrain_kind
  std::string expert;  // the acting expert's kind
};
// Throws Error naming the record when it lacks moe-run's fields.
SelectionStep selection_step_from_record(const io::Fields& f, const std::string& controller);

// Per controller: episodes, steps, selection_accuracy (steps whose expert is the true kind's / steps),
// switches_per_episode, changes (of the true kind within episodes), resolved (changes after which the right expert
// acted before the next change or the episode's end), mean_delay_s and max_delay_s (over resolved changes: the
// time from the first step on the new kind to the first step the right expert acted in; 0 when it already did).
// Steps must come in stream order.
Table selection_table(const std::vector<SelectionStep>& steps);
// Selection accuracy over episode time, per controller, in bins of `bin` seconds.
Table selection_time_table(const std::vector<SelectionStep>& steps, double bin);

}  // namespace wh::metrics
