// Fitting a selector: split by episode, train each candidate, stop early, keep the better, evaluate.
#include "selector/fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <sstream>

#include "core/rng.hpp"
#include "core/text.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/stream.hpp"
#include "nn/adam.hpp"
#include "nn/softmax.hpp"

namespace wh::selector {

namespace {

constexpr int kEvalBatch = 256;

struct Band {
  const char* name;
  int lo, hi;
};
constexpr Band kBands[] = {{"1-2", 1, 2}, {"3-5", 3, 5}, {"6-10", 6, 10}};

// Seeded Fisher-Yates shuffle.
template <typename T>
void shuffle(std::vector<T>& v, Rng& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.below(i)]);
}

// The normalised input columns of windows `which` of `set` into x (width x which.size()).
void gather(const WindowSet& set, const nn::RunningNormalizer& norm, const size_t* which, size_t count, nn::Matrix& x) {
  const int rows = set.shape.rows();
  for (size_t j = 0; j < count; ++j) {
    std::memcpy(x.col(static_cast<Eigen::Index>(j)).data(), set.window(which[j]), set.width() * sizeof(float));
    nn::MatrixMap m(x.col(static_cast<Eigen::Index>(j)).data(), set.obs_size, rows);
    norm.normalize(m, m);
  }
}

double mean_present(const std::vector<double>& v) {
  double sum = 0;
  int n = 0;
  for (double a : v)
    if (!std::isnan(a)) sum += a, ++n;
  return n ? sum / n : 0.0;
}

// Class-balanced accuracy of a confusion matrix restricted to some windows.
struct Tally {
  std::vector<std::vector<long long>> confusion;
  explicit Tally(size_t k) : confusion(k, std::vector<long long>(k, 0)) {}
  long long total() const {
    long long n = 0;
    for (const auto& row : confusion) n += std::accumulate(row.begin(), row.end(), 0LL);
    return n;
  }
  double accuracy() const {
    long long right = 0;
    for (size_t c = 0; c < confusion.size(); ++c) right += confusion[c][c];
    const long long n = total();
    return n ? static_cast<double>(right) / static_cast<double>(n) : 0.0;
  }
  std::vector<double> recalls() const {
    std::vector<double> out;
    for (size_t c = 0; c < confusion.size(); ++c) {
      const long long n = std::accumulate(confusion[c].begin(), confusion[c].end(), 0LL);
      out.push_back(n ? static_cast<double>(confusion[c][c]) / static_cast<double>(n)
                      : std::numeric_limits<double>::quiet_NaN());
    }
    return out;
  }
};

// The class index of each window of `set` (-1 for kinds that are no class).
std::vector<int> class_labels(const WindowSet& set, const Selector& sel) {
  std::vector<int> out(set.size());
  for (size_t i = 0; i < set.size(); ++i) out[i] = sel.class_of(terrain::all_kinds()[static_cast<size_t>(set.kind[i])]);
  return out;
}

// The network spec of a candidate for windows of `data` and `classes` classes.
NetSpec candidate_spec(Arch arch, const WindowSet& data, int classes, const FitOptions& o) {
  NetSpec s;
  s.arch = arch;
  s.rows = data.shape.rows();
  s.channels = data.obs_size;
  s.classes = classes;
  s.hidden = arch == Arch::mlp ? o.mlp_hidden : o.conv_hidden;
  s.conv_channels = o.conv_channels;
  s.kernel = std::min(o.conv_kernel, s.rows);
  s.stride = o.conv_stride;
  return s;
}

// Trains one candidate with early stopping; leaves the best validation epoch's parameters in c.net.
void train(Candidate& c, const WindowSet& data, const Selector& sel, const std::vector<int>& labels,
           const std::vector<size_t>& train_idx, const std::vector<size_t>& val_idx, const FitOptions& o, Rng rng) {
  SelectorNet& net = *c.net;
  net.init(rng);
  const int classes = static_cast<int>(sel.classes.size());
  std::vector<float> weight(static_cast<size_t>(classes), 1.f);
  if (o.balance) {
    std::vector<long long> count(static_cast<size_t>(classes), 0);
    for (size_t i : train_idx) ++count[static_cast<size_t>(labels[i])];
    for (int k = 0; k < classes; ++k)
      if (count[static_cast<size_t>(k)] > 0)
        weight[static_cast<size_t>(k)] = static_cast<float>(static_cast<double>(train_idx.size()) /
                                                            (classes * static_cast<double>(count[static_cast<size_t>(k)])));
  }
  const size_t batch = std::min<size_t>(static_cast<size_t>(std::max(1, o.batch)), train_idx.size());
  nn::Matrix x(static_cast<Eigen::Index>(data.width()), static_cast<Eigen::Index>(batch));
  nn::Matrix grad(classes, static_cast<Eigen::Index>(batch));
  std::vector<int> y(batch);
  nn::Adam adam(net.param_count());
  std::vector<float> best(net.params(), net.params() + net.param_count());
  double best_score = -1;
  std::vector<size_t> order = train_idx;
  for (int epoch = 1; epoch <= o.epochs; ++epoch) {
    shuffle(order, rng);
    double loss = 0;
    size_t batches = 0;
    for (size_t first = 0; first + batch <= order.size(); first += batch) {  // whole batches only
      gather(data, sel.normalizer, order.data() + first, batch, x);
      for (size_t j = 0; j < batch; ++j) y[j] = labels[order[first + j]];
      loss += nn::softmax_cross_entropy(net.forward(x), y.data(), weight.data(), grad);
      net.backward(grad);
      adam.step(net.params(), net.grads(), o.learning_rate);
      ++batches;
    }
    const Evaluation v = evaluate(net, sel, data, val_idx);
    c.epochs_run = epoch;
    if (!o.quiet)
      std::fprintf(stderr, "selector-fit: %s epoch %d: loss %.4f, validation %.4f (balanced %.4f)\n",
                   arch_name(c.arch).c_str(), epoch, batches ? loss / static_cast<double>(batches) : 0.0, v.accuracy,
                   v.balanced);
    if (v.balanced > best_score) {
      best_score = v.balanced;
      c.best_epoch = epoch;
      std::copy(net.params(), net.params() + net.param_count(), best.begin());
    } else if (epoch - c.best_epoch >= o.patience) {
      break;
    }
  }
  std::copy(best.begin(), best.end(), net.params());
  c.validation_balanced = best_score;
}

io::Map evaluation_map(const Evaluation& e, const std::vector<std::string>& classes) {
  io::Map per_class;
  for (size_t k = 0; k < classes.size(); ++k)
    per_class.put(classes[k], std::isnan(e.class_accuracy[k]) ? -1.0 : e.class_accuracy[k]);
  std::vector<io::Map> bands;
  for (const Evaluation::Band& b : e.bands) {
    io::Map m;
    m.put("levels", b.levels).put("windows", b.windows).put("accuracy", b.accuracy).put("balanced", b.balanced);
    bands.push_back(m);
  }
  io::Map m;
  m.put("windows", e.windows).put("skipped", e.skipped).put("accuracy", e.accuracy).put("balanced", e.balanced);
  m.put("class_accuracy", per_class).put("levels", bands).put("confusion", e.confusion);
  return m;
}

}  // namespace

Evaluation evaluate(SelectorNet& net, const Selector& sel, const WindowSet& set, const std::vector<size_t>& which) {
  const size_t k = sel.classes.size();
  const std::vector<int> labels = class_labels(set, sel);
  Tally all(k);
  std::vector<Tally> bands(std::size(kBands), Tally(k));
  Evaluation e;
  std::vector<size_t> kept;
  for (size_t i : which) {
    if (labels[i] < 0) ++e.skipped;
    else kept.push_back(i);
  }
  nn::Matrix x(static_cast<Eigen::Index>(set.width()), kEvalBatch);
  for (size_t first = 0; first < kept.size(); first += kEvalBatch) {
    const size_t count = std::min<size_t>(kEvalBatch, kept.size() - first);
    gather(set, sel.normalizer, kept.data() + first, count, x);
    nn::ConstMatrixMap logits = net.forward(x.leftCols(static_cast<Eigen::Index>(count)));
    for (size_t j = 0; j < count; ++j) {
      Eigen::Index predicted = 0;
      logits.col(static_cast<Eigen::Index>(j)).maxCoeff(&predicted);
      const size_t i = kept[first + j];
      const int truth = labels[i];
      ++all.confusion[static_cast<size_t>(truth)][static_cast<size_t>(predicted)];
      for (size_t b = 0; b < std::size(kBands); ++b)
        if (set.level[i] >= kBands[b].lo && set.level[i] <= kBands[b].hi)
          ++bands[b].confusion[static_cast<size_t>(truth)][static_cast<size_t>(predicted)];
    }
  }
  e.confusion = all.confusion;
  e.windows = all.total();
  e.accuracy = all.accuracy();
  e.class_accuracy = all.recalls();
  e.balanced = mean_present(e.class_accuracy);
  for (size_t b = 0; b < std::size(kBands); ++b)
    e.bands.push_back({kBands[b].name, bands[b].total(), bands[b].accuracy(), mean_present(bands[b].recalls())});
  return e;
}

FitResult fit_selector(const WindowSet& data, const WindowSet* test, const FitOptions& o) {
  if (data.size() == 0) throw Error("the inputs hold no history windows (rollout --history-every)");
  if (o.models.empty()) throw BadValue("model", "expected at least one of mlp, conv");
  if (!(o.validation > 0 && o.validation < 1)) throw BadValue("validation", "expected a fraction in (0, 1)");
  if (o.epochs < 1) throw BadValue("epochs", "expected at least 1");
  if (o.patience < 1) throw BadValue("patience", "expected at least 1");
  if (o.batch < 1) throw BadValue("batch", "expected at least 1");
  if (test && test->size() == 0)
    throw Error("the --test inputs hold no history windows (rollout --history-every)");
  if (test) {
    const std::string differ = test->source + ": --test windows differ from the training windows (" + data.source +
                               ") in ";
    const std::string layout = task::layout_difference(test->layout, data.layout);
    if (test->control_dt != data.control_dt)
      throw Error(differ + "control period: " + number_text(test->control_dt) + " s against " +
                  number_text(data.control_dt) + " s");
    if (test->shape.steps != data.shape.steps)
      throw Error(differ + "length: " + std::to_string(test->shape.steps) + " steps against " +
                  std::to_string(data.shape.steps));
    if (test->shape.every != data.shape.every)
      throw Error(differ + "rate: every " + std::to_string(test->shape.every) + " steps against every " +
                  std::to_string(data.shape.every));
    if (test->robot != data.robot) throw Error(differ + "robot: '" + test->robot + "' against '" + data.robot + "'");
    if (!layout.empty()) throw Error(differ + "observations: " + layout);
  }
  FitResult r;
  Selector& sel = r.selector;
  for (size_t k = 0; k < terrain::all_kinds().size(); ++k)
    if (std::find(data.kind.begin(), data.kind.end(), static_cast<int>(k)) != data.kind.end()) {
      sel.kinds.push_back(terrain::all_kinds()[k]);
      sel.classes.push_back(terrain::kind_name(terrain::all_kinds()[k]));
    }
  if (sel.classes.size() < 2)
    throw Error("the windows are all of one terrain kind (" + sel.classes.front() +
                "): a selector needs at least two");
  sel.control_dt = data.control_dt;
  sel.shape = data.shape;
  sel.layout = data.layout;
  sel.robot = data.robot;

  // Episodes to one side or the other, never split.
  Rng rng(o.seed);
  const int episodes = *std::max_element(data.episode.begin(), data.episode.end()) + 1;
  std::vector<int> ids(static_cast<size_t>(episodes));
  std::iota(ids.begin(), ids.end(), 0);
  Rng split_rng = rng.split(0);
  shuffle(ids, split_rng);
  const int n_val = std::clamp(static_cast<int>(std::lround(o.validation * episodes)), 1, std::max(1, episodes - 1));
  std::vector<uint8_t> is_val(static_cast<size_t>(episodes), 0);
  for (int i = 0; i < n_val; ++i) is_val[static_cast<size_t>(ids[static_cast<size_t>(i)])] = 1;
  std::vector<size_t> train_idx, val_idx;
  for (size_t i = 0; i < data.size(); ++i) (is_val[static_cast<size_t>(data.episode[i])] ? val_idx : train_idx).push_back(i);
  if (train_idx.empty() || val_idx.empty() || episodes < 2)
    throw Error(std::to_string(episodes) +
                " episode(s) cannot be split into training and validation: collect more episodes");
  // The classes come from every window, but only the training windows teach: with one kind among them the
  // selector would name that kind whatever it is shown.
  std::vector<uint8_t> trained(terrain::all_kinds().size(), 0);
  for (size_t i : train_idx) trained[static_cast<size_t>(data.kind[i])] = 1;
  if (std::count(trained.begin(), trained.end(), 1) < 2)
    throw Error("the training episodes (" + std::to_string(episodes - n_val) + " of " + std::to_string(episodes) +
                ", the rest held out for validation) are all of one terrain kind (" +
                terrain::kind_name(terrain::all_kinds()[static_cast<size_t>(data.kind[train_idx.front()])]) +
                "): a selector needs at least two; collect more episodes of the others");
  r.train_windows = static_cast<long long>(train_idx.size());
  r.validation_windows = static_cast<long long>(val_idx.size());
  r.validation_episodes = n_val;
  r.train_episodes = episodes - n_val;

  // The normaliser over every row of the training windows.
  sel.normalizer = nn::RunningNormalizer(data.obs_size);
  for (size_t i : train_idx)
    sel.normalizer.update(nn::ConstMatrixMap(data.window(i), data.obs_size, data.shape.rows()));

  const std::vector<int> labels = class_labels(data, sel);
  std::vector<size_t> test_idx;
  if (test)
    for (size_t i = 0; i < test->size(); ++i) test_idx.push_back(i);
  r.held_out = test ? "test" : "validation";
  for (size_t m = 0; m < o.models.size(); ++m) {
    Candidate& c = r.candidates.emplace_back();
    c.arch = o.models[m];
    c.net = std::make_unique<SelectorNet>(candidate_spec(c.arch, data, static_cast<int>(sel.classes.size()), o));
    train(c, data, sel, labels, train_idx, val_idx, o, rng.split(1 + m));
    c.held_out = test ? evaluate(*c.net, sel, *test, test_idx) : evaluate(*c.net, sel, data, val_idx);
    if (c.validation_balanced > r.candidates[static_cast<size_t>(r.chosen)].validation_balanced) r.chosen = static_cast<int>(m);
  }
  // The selector owns a copy of the chosen network.
  const SelectorNet& best = *r.candidates[static_cast<size_t>(r.chosen)].net;
  auto net = std::make_shared<SelectorNet>(best.spec());
  std::copy(best.params(), best.params() + best.param_count(), net->params());
  sel.net = net;
  return r;
}

io::Map report_map(const FitResult& r) {
  const Selector& sel = r.selector;
  std::vector<io::Map> cands;
  for (const Candidate& c : r.candidates) {
    io::Map m;
    m.put("model", arch_name(c.arch)).put("params", static_cast<long long>(c.net->param_count()));
    m.put("epochs_run", c.epochs_run).put("best_epoch", c.best_epoch).put("validation_balanced", c.validation_balanced);
    m.put("held_out", evaluation_map(c.held_out, sel.classes));
    cands.push_back(m);
  }
  io::Map m;
  m.put("chosen", arch_name(r.candidates[static_cast<size_t>(r.chosen)].arch)).put("held_out_set", r.held_out);
  m.put("classes", sel.classes);
  m.put("train_windows", r.train_windows).put("train_episodes", r.train_episodes);
  m.put("validation_windows", r.validation_windows).put("validation_episodes", r.validation_episodes);
  m.put("window_s", sel.window_s()).put("rate_s", sel.rate_s()).put("rows", sel.shape.rows());
  m.put("candidates", cands);
  return m;
}

io::Map training_map(const FitResult& r, const std::vector<std::string>& inputs, const std::vector<std::string>& tests,
                     const FitOptions& o) {
  std::vector<std::string> models;
  for (Arch a : o.models) models.push_back(arch_name(a));
  io::Map m;
  m.put("inputs", inputs).put("test", tests).put("seed", o.seed).put("models", models);
  m.put("validation", o.validation).put("epochs", o.epochs).put("patience", o.patience).put("batch", o.batch);
  m.put("learning_rate", o.learning_rate).put("balance", o.balance);
  m.put("report", report_map(r));
  return m;
}

std::string report_json(const FitResult& r) {
  const std::string bytes = report_map(r).bytes();
  const msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  std::string out;
  io::to_json(oh.get(), out);
  return out + "\n";
}

std::string report_text(const FitResult& r) {
  const Selector& sel = r.selector;
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(4);
  s << "windows: " << r.train_windows << " training (" << r.train_episodes << " episodes), " << r.validation_windows
    << " validation (" << r.validation_episodes << " episodes); window " << sel.window_s() << " s, a row every "
    << sel.rate_s() << " s (" << sel.shape.rows() << " rows)\n";
  s << "model  params  epochs  best  validation_balanced  " << r.held_out << "_accuracy  " << r.held_out
    << "_balanced  balanced_1-2  balanced_3-5  balanced_6-10\n";
  for (size_t m = 0; m < r.candidates.size(); ++m) {
    const Candidate& c = r.candidates[m];
    s << arch_name(c.arch) << (static_cast<int>(m) == r.chosen ? "*" : " ") << "  " << c.net->param_count() << "  "
      << c.epochs_run << "  " << c.best_epoch << "  " << c.validation_balanced << "  " << c.held_out.accuracy << "  "
      << c.held_out.balanced;
    for (const Evaluation::Band& b : c.held_out.bands) {
      if (b.windows) s << "  " << b.balanced << " (" << b.windows << ")";
      else s << "  - (0)";
    }
    s << "\n";
  }
  const Evaluation& e = r.candidates[static_cast<size_t>(r.chosen)].held_out;
  s << "chosen (*): " << arch_name(r.candidates[static_cast<size_t>(r.chosen)].arch) << "; " << r.held_out
    << " windows " << e.windows;
  if (e.skipped) s << " (" << e.skipped << " of kinds that are no class skipped)";
  s << "\nconfusion (rows: true kind, columns: predicted), accuracy per class\n";
  s << "true\\predicted";
  for (const std::string& c : sel.classes) s << "  " << c;
  s << "  accuracy\n";
  for (size_t k = 0; k < sel.classes.size(); ++k) {
    s << sel.classes[k];
    for (long long n : e.confusion[k]) s << "  " << n;
    s << "  " << e.class_accuracy[k] << "\n";
  }
  return s.str();
}

}  // namespace wh::selector
