// The observation history ring behind every history window (rollout's records, selector-fit, moe-run).
#include "control/history.hpp"

#include <algorithm>
#include <string>

#include "core/error.hpp"

namespace wh::control {

ObsHistory::ObsHistory(int steps, int obs_size) : steps_(steps), obs_size_(obs_size) {
  if (steps < 1 || obs_size < 1)
    throw UsageError("history: a window needs at least one step of at least one value (got " + std::to_string(steps) +
                     " x " + std::to_string(obs_size) + ")");
  rows_.assign(2 * static_cast<size_t>(steps) * static_cast<size_t>(obs_size), 0.f);
  tags_.assign(2 * static_cast<size_t>(steps), 0);
}

void ObsHistory::push(const float* obs, int tag) {
  const size_t slot = static_cast<size_t>(count_ % steps_);
  const size_t width = static_cast<size_t>(obs_size_);
  std::copy(obs, obs + width, rows_.begin() + static_cast<long>(slot * width));
  std::copy(obs, obs + width, rows_.begin() + static_cast<long>((slot + static_cast<size_t>(steps_)) * width));
  tags_[slot] = tags_[slot + static_cast<size_t>(steps_)] = tag;
  ++count_;
}

size_t ObsHistory::start() const {
  // The oldest of the last steps_ rows sits just after the newest one in the ring.
  return static_cast<size_t>(count_ % steps_);
}

const float* ObsHistory::window() const { return rows_.data() + start() * static_cast<size_t>(obs_size_); }

int ObsHistory::tag(int j) const { return tags_[start() + static_cast<size_t>(j)]; }

bool ObsHistory::uniform() const {
  const int* first = tags_.data() + start();
  return std::all_of(first, first + steps_, [&](int t) { return t == *first; });
}

}  // namespace wh::control
