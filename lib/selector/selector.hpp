// The terrain selector (a wheely.selector file, written by selector-fit): from the last window of blind
// observations it names the terrain kind under the robot. The file holds the network, the per-observation
// normaliser, the window's length and sampling rate, the observation layout it was fitted on, and the classes
// with the terrain kind each one maps to.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "io/record.hpp"
#include "io/stream.hpp"
#include "nn/normalizer.hpp"
#include "selector/network.hpp"
#include "task/observation.hpp"
#include "terrain/terrain.hpp"

namespace wh::selector {

inline constexpr const char* kSelectorFormat = "wheely.selector";
inline constexpr int kSelectorMajor = 1;
inline constexpr int kSelectorMinor = 0;

// Which rows of a history window the selector looks at: every `every`-th control step, ending at the newest.
struct WindowShape {
  int steps = 0;  // control steps in a whole window (rollout's history)
  int every = 1;  // control steps between the rows the selector sees
  int rows() const { return (steps - 1) / every + 1; }
  int first() const { return steps - 1 - (rows() - 1) * every; }  // the oldest row used
};

// The rows the selector sees of a window (steps x obs_size floats, oldest first) into out (rows x obs_size).
void subsample(const WindowShape& shape, int obs_size, const float* window, float* out);

struct Selector {
  std::string path;
  std::vector<std::string> classes;  // class names, in network output order
  std::vector<terrain::Kind> kinds;  // the terrain kind each class names
  double control_dt = 0.02;          // s per history row
  WindowShape shape;
  task::ObsLayout layout;            // the observations it was fitted on
  std::string robot;                 // the robot whose histories it was fitted on (its URDF's name); older: empty
  nn::RunningNormalizer normalizer;  // per observation element, over every row of the training windows
  std::shared_ptr<const SelectorNet> net;
  io::Map training;                  // how it was fitted: inputs, seed, the models compared, their reports

  double window_s() const { return shape.steps * control_dt; }
  double rate_s() const { return shape.every * control_dt; }
  int obs_size() const { return static_cast<int>(layout.names.size()); }
  // The class that names kind k, or -1.
  int class_of(terrain::Kind k) const;
};

// The file's body (everything but the common header keys).
io::Map selector_map(const Selector& s);
// Writes the selector atomically with the header's producer and args.
void write_selector(const std::string& path, const Selector& s, const std::string& producer, const io::Map& args);
// Reads and checks a selector file; throws Error naming the file and the field.
std::shared_ptr<const Selector> read_selector(const std::string& path);

// A selector at work: class probabilities for history windows. One per thread (it owns its work buffers).
class Classifier {
 public:
  explicit Classifier(std::shared_ptr<const Selector> selector);
  const Selector& selector() const { return *selector_; }
  // Probabilities (one per class) for a whole window (shape.steps x obs_size floats, oldest first); valid until
  // the next call. Allocation-free.
  const float* classify(const float* window);

 private:
  std::shared_ptr<const Selector> selector_;
  std::unique_ptr<SelectorNet> net_;
  nn::Matrix input_;  // rows x obs_size values, one column
  nn::Matrix probs_;
};

}  // namespace wh::selector
