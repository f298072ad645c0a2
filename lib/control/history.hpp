// The observation history a controller has seen: the last `steps` observations (obs_size floats each) and a tag per
// row (rollout: the terrain kind under the robot), in a ring stored twice over, so the whole window, oldest row
// first, is always one contiguous array (window()) with no copy. The layout of every history window in the
// toolchain: rollout's `history` records, selector-fit's inputs and moe-run's selector all read it this way.
#pragma once
#include <cstddef>
#include <vector>

namespace wh::control {

class ObsHistory {
 public:
  ObsHistory() = default;
  // A window of `steps` rows of `obs_size` floats (both at least 1).
  ObsHistory(int steps, int obs_size);

  int steps() const { return steps_; }
  int obs_size() const { return obs_size_; }
  // Observations pushed since the last clear().
  long long count() const { return count_; }
  // A whole window has been seen.
  bool full() const { return count_ >= steps_; }
  // Forgets every row (a new episode).
  void clear() { count_ = 0; }
  // Appends one observation (obs_size floats) with its tag; allocation-free.
  void push(const float* obs, int tag = 0);
  // The last steps() rows, oldest first (steps x obs_size floats, row-major); meaningful once full().
  const float* window() const;
  // The tag of row j of window() (0 = oldest).
  int tag(int j) const;
  // True when every row of the window carries the same tag.
  bool uniform() const;

 private:
  size_t start() const;  // slot of the oldest row of the window

  int steps_ = 0, obs_size_ = 0;
  long long count_ = 0;
  std::vector<float> rows_;  // 2 x steps rows: slot k and k + steps hold the same observation
  std::vector<int> tags_;    // likewise
};

}  // namespace wh::control
