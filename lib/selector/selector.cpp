// The terrain selector's file (written, and checked on reading) and the classifier that runs it on windows.
#include "selector/selector.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "nn/softmax.hpp"
#include "task/settings.hpp"

namespace wh::selector {

void subsample(const WindowShape& shape, int obs_size, const float* window, float* out) {
  const size_t width = static_cast<size_t>(obs_size);
  for (int r = 0; r < shape.rows(); ++r) {
    const float* row = window + static_cast<size_t>(shape.first() + r * shape.every) * width;
    std::copy(row, row + width, out + static_cast<size_t>(r) * width);
  }
}

int Selector::class_of(terrain::Kind k) const {
  const auto it = std::find(kinds.begin(), kinds.end(), k);
  return it == kinds.end() ? -1 : static_cast<int>(it - kinds.begin());
}

io::Map selector_map(const Selector& s) {
  // Its readers refuse what no run's control period gives: a selector that could not be read back is not written.
  if (const std::string problem = task::control_period_problem(s.control_dt); !problem.empty() ||
      !std::isfinite(s.window_s()))
    throw Error("selector: control_dt: expected " + (problem.empty() ? "a finite window" : problem));
  std::vector<std::string> kind_names;
  for (const terrain::Kind& k : s.kinds) kind_names.push_back(terrain::kind_name(k));
  io::Map m;
  m.put("classes", s.classes).put("class_kinds", kind_names);
  m.put("control_dt", s.control_dt).put("window_s", s.window_s()).put("rate_s", s.rate_s());
  m.put("window_steps", s.shape.steps).put("every", s.shape.every).put("rows", s.shape.rows());
  m.put("observation_layout", task::to_map(s.layout));
  if (!s.robot.empty()) m.put("robot", s.robot);
  m.put("normalizer", s.normalizer.to_map());
  m.put("network", s.net->to_map());
  m.put("training", s.training);
  return m;
}

void write_selector(const std::string& path, const Selector& s, const std::string& producer, const io::Map& args) {
  io::StreamHeader h;
  h.format = kSelectorFormat;
  h.version_major = kSelectorMajor;
  h.version_minor = kSelectorMinor;
  h.producer = producer;
  h.args = args;
  io::write_object_file(path, h, selector_map(s));
}

std::shared_ptr<const Selector> read_selector(const std::string& path) {
  auto s = std::make_shared<Selector>();
  s->path = path;
  io::Reader in(path, kSelectorFormat, kSelectorMajor);
  const io::Fields& f = in.header();
  try {
    const msgpack::object& classes = f.get("classes");
    const msgpack::object& kinds = f.get("class_kinds");
    if (classes.type != msgpack::type::ARRAY || kinds.type != msgpack::type::ARRAY ||
        classes.via.array.size != kinds.via.array.size || classes.via.array.size < 2)
      f.fail("classes", "at least two class names and as many class_kinds");
    for (uint32_t i = 0; i < classes.via.array.size; ++i) {
      const msgpack::object& c = classes.via.array.ptr[i];
      const msgpack::object& k = kinds.via.array.ptr[i];
      if (c.type != msgpack::type::STR || k.type != msgpack::type::STR) f.fail("classes", "strings");
      s->classes.emplace_back(c.via.str.ptr, c.via.str.size);
      s->kinds.push_back(terrain::parse_kind(std::string(k.via.str.ptr, k.via.str.size)));
    }
    s->control_dt = f.number("control_dt");
    if (const std::string problem = task::control_period_problem(s->control_dt); !problem.empty())
      f.fail("control_dt", problem);
    s->shape.steps = static_cast<int>(f.integer("window_steps"));
    s->shape.every = static_cast<int>(f.integer("every"));
    if (s->shape.steps < 1 || s->shape.every < 1 || s->shape.every > s->shape.steps)
      f.fail("every", "1 <= every <= window_steps");
    s->layout = task::obs_layout_from_fields(f.map("observation_layout"));
    if (f.has("robot")) s->robot = f.string("robot");
    s->normalizer = nn::RunningNormalizer::from_fields(f.map("normalizer"), true);
    if (s->normalizer.dim() != s->obs_size()) f.fail("normalizer", "one entry per observation element");
    std::unique_ptr<SelectorNet> net = SelectorNet::from_fields(f.map("network"));
    if (net->spec().rows != s->shape.rows() || net->spec().channels != s->obs_size() ||
        net->spec().classes != static_cast<int>(s->classes.size()))
      f.fail("network", "a network over the window's rows x observations with one output per class");
    s->net = std::move(net);
  } catch (const UsageError& e) {
    throw Error(in.name() + ": " + e.what());
  }
  if (in.next() != nullptr) throw Error(in.name() + ": expected a single-object selector file, found more records");
  return s;
}

Classifier::Classifier(std::shared_ptr<const Selector> selector) : selector_(std::move(selector)) {
  net_ = std::make_unique<SelectorNet>(selector_->net->spec());
  std::memcpy(net_->params(), selector_->net->params(), net_->param_count() * sizeof(float));
  input_.resize(selector_->shape.rows() * selector_->obs_size(), 1);
  probs_.resize(static_cast<Eigen::Index>(selector_->classes.size()), 1);
  net_->forward(input_);  // sizes the network's buffers for one window
}

const float* Classifier::classify(const float* window) {
  const Selector& s = *selector_;
  subsample(s.shape, s.obs_size(), window, input_.data());
  nn::MatrixMap rows(input_.data(), s.obs_size(), s.shape.rows());
  s.normalizer.normalize(rows, rows);
  nn::softmax(net_->forward(input_), probs_);
  return probs_.data();
}

}  // namespace wh::selector
