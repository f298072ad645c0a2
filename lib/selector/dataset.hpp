// The selector's data: the `history` records of wheely.rollout streams (rollout or moe-run --history-every),
// each window subsampled to the rows the selector sees and labelled with the terrain kind under the robot at
// the window's newest step (a window that straddles a change of terrain takes the kind it has reached: that is
// the answer the mixture needs at that moment).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "selector/selector.hpp"
#include "task/observation.hpp"

namespace wh::selector {

struct WindowSet {
  WindowShape shape;
  int obs_size = 0;
  double control_dt = 0;
  task::ObsLayout layout;
  std::string robot;            // the robot the histories were recorded on (the rollout headers' name)
  std::string source;           // the first input's name, for messages
  std::vector<float> rows;      // per window: shape.rows() x obs_size raw observations, oldest first
  std::vector<int> kind;        // index into terrain::all_kinds()
  std::vector<int> level;
  std::vector<int> episode;     // unique over every input: windows of one episode share it
  std::vector<uint8_t> uniform; // the whole window over one kind
  size_t size() const { return kind.size(); }
  size_t width() const { return static_cast<size_t>(shape.rows()) * static_cast<size_t>(obs_size); }
  const float* window(size_t i) const { return rows.data() + i * width(); }
};

// Reads every input's history records, keeping every `rate_s`-th second's row (rounded to control steps).
// All inputs must agree on control dt, window length, robot and observation layout, and the layout must be this
// version's (52 observations); throws Error naming the file, the record and what was expected.
WindowSet read_histories(const std::vector<std::string>& inputs, double rate_s);

}  // namespace wh::selector
