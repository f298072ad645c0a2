// Fitting a selector: split the windows by episode into training and validation (never windows of one episode
// on both sides), train each candidate network with Adam on class-weighted softmax cross-entropy, stop early on
// the validation's class-balanced accuracy, keep the better candidate, and evaluate it on held-out windows.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/record.hpp"
#include "selector/dataset.hpp"
#include "selector/network.hpp"
#include "selector/selector.hpp"

namespace wh::selector {

struct FitOptions {
  std::vector<Arch> models{Arch::mlp, Arch::conv};  // the candidates, compared on validation
  std::vector<int> mlp_hidden{64};       // the MLP over the whole subsampled window
  int conv_channels = 32, conv_kernel = 4, conv_stride = 2;
  std::vector<int> conv_hidden{32};      // the convolution's head, over its pooled features
  double validation = 0.2;               // fraction of the episodes held out for early stopping
  int epochs = 60, patience = 8, batch = 128;
  double learning_rate = 1e-3;
  uint64_t seed = 1;
  bool balance = true;                   // weight each class's loss by its inverse frequency
  bool quiet = false;                    // no progress lines on stderr
};

// Accuracy of a network on a set of windows.
struct Evaluation {
  std::vector<std::vector<long long>> confusion;  // [true class][predicted class]
  std::vector<double> class_accuracy;             // recall of each class (NaN: no window of it)
  long long windows = 0, skipped = 0;             // skipped: windows of kinds that are no class
  double accuracy = 0, balanced = 0;              // over windows; mean over the classes present
  struct Band {
    std::string levels;  // "1-2", "3-5", "6-10"
    long long windows = 0;
    double accuracy = 0, balanced = 0;
  };
  std::vector<Band> bands;
};

struct Candidate {
  Arch arch = Arch::mlp;
  std::unique_ptr<SelectorNet> net;
  int epochs_run = 0, best_epoch = 0;
  double validation_balanced = 0;
  Evaluation held_out;
};

struct FitResult {
  Selector selector;                 // the chosen candidate
  std::vector<Candidate> candidates; // every candidate, in FitOptions::models order
  int chosen = 0;
  std::string held_out;              // "test" (windows from --test inputs) or "validation"
  long long train_windows = 0, validation_windows = 0, train_episodes = 0, validation_episodes = 0;
};

// Fits on `data`; evaluates on `test` when given (windows from terrains training never saw), else on the
// validation windows. Throws Error when a split side is empty or there are fewer than two classes.
FitResult fit_selector(const WindowSet& data, const WindowSet* test, const FitOptions& o);
// The networks' predictions on a set of windows, as an Evaluation over `selector`'s classes.
Evaluation evaluate(SelectorNet& net, const Selector& selector, const WindowSet& set, const std::vector<size_t>& which);

// The report: every candidate's held-out figures and the chosen one's confusion matrix, as a map (--json, and
// the selector file's `training.report`) and as text.
io::Map report_map(const FitResult& r);
std::string report_text(const FitResult& r);
// What the selector file records of its fit: inputs, settings and the report.
io::Map training_map(const FitResult& r, const std::vector<std::string>& inputs, const std::vector<std::string>& tests,
                     const FitOptions& o);
// The report map as one JSON line.
std::string report_json(const FitResult& r);

}  // namespace wh::selector
