#include "control/gate.hpp"

#include <cstring>
#include <filesystem>

#include "io/bad_value.hpp"
#include "io/error.hpp"
#include "io/input_file.hpp"
#include "io/stream.hpp"
#include "nn/serial.hpp"
#include "task/observation.hpp"

namespace wh::control {

namespace {
constexpr int kMaxFrames = 200;
constexpr int kMaxStride = 500;
constexpr int kMaxExperts = 16;

}  // namespace

int GateLayout::feature_rows() const { return (frames + 1) * task::kObsSize; }
int GateLayout::input_rows() const { return feature_rows() + experts * task::kActionSize; }

void GateLayout::validate(const std::string& context) const {
  if (experts < 1 || experts > kMaxExperts)
    throw UsageError(context + ": expected 1 to " + std::to_string(kMaxExperts) + " experts, got " + std::to_string(experts));
  if (frames < 0 || frames > kMaxFrames)
    throw UsageError(context + ": expected 0 to " + std::to_string(kMaxFrames) + " history frames, got " + std::to_string(frames));
  if (stride < 1 || stride > kMaxStride)
    throw UsageError(context + ": expected a history stride of 1 to " + std::to_string(kMaxStride) + " control steps, got " +
                     std::to_string(stride));
}

io::Map GateLayout::to_map() const {
  io::Map m;
  m.put("experts", experts).put("frames", frames).put("stride", stride);
  return m;
}

GateLayout GateLayout::from_fields(const io::Fields& f) {
  GateLayout l;
  l.experts = nn::read_size(f, "experts", kMaxExperts);
  const int64_t frames = f.integer("frames");
  if (frames < 0 || frames > kMaxFrames) f.fail("frames", "an integer from 0 to " + std::to_string(kMaxFrames));
  l.frames = static_cast<int>(frames);
  l.stride = nn::read_size(f, "stride", kMaxStride);
  return l;
}

GateHistory::GateHistory(const GateLayout& layout, int robots)
    : layout_(layout), robots_(robots), steps_(layout.history_steps()) {
  rows_.assign(static_cast<size_t>(robots) * static_cast<size_t>(steps_) * task::kObsSize, 0.f);
  head_.assign(static_cast<size_t>(robots), 0);
}

void GateHistory::start(int robot, const float* obs) {
  float* ring = rows_.data() + static_cast<size_t>(robot) * static_cast<size_t>(steps_) * task::kObsSize;
  for (int k = 0; k < steps_; ++k) std::memcpy(ring + static_cast<size_t>(k) * task::kObsSize, obs, sizeof(float) * task::kObsSize);
  head_[static_cast<size_t>(robot)] = 0;
}

void GateHistory::push(int robot, const float* obs) {
  int& head = head_[static_cast<size_t>(robot)];
  head = (head + 1) % steps_;
  float* ring = rows_.data() + static_cast<size_t>(robot) * static_cast<size_t>(steps_) * task::kObsSize;
  std::memcpy(ring + static_cast<size_t>(head) * task::kObsSize, obs, sizeof(float) * task::kObsSize);
}

void GateHistory::features(int robot, const nn::RunningNormalizer* normalizer, float* out) const {
  const float* ring = rows_.data() + static_cast<size_t>(robot) * static_cast<size_t>(steps_) * task::kObsSize;
  const int head = head_[static_cast<size_t>(robot)];
  for (int f = 0; f <= layout_.frames; ++f) {
    const int slot = ((head - f * layout_.stride) % steps_ + steps_) % steps_;
    const float* src = ring + static_cast<size_t>(slot) * task::kObsSize;
    float* dst = out + static_cast<size_t>(f) * task::kObsSize;
    if (normalizer) {
      nn::MatrixMap o(dst, task::kObsSize, 1);
      normalizer->normalize(nn::ConstMatrixMap(src, task::kObsSize, 1), o);
    } else {
      std::memcpy(dst, src, sizeof(float) * task::kObsSize);
    }
  }
}

io::Map GateHistory::save_state() const {
  io::Map m;
  m.put("robots", robots_).put("steps", steps_).put("head", head_).put("rows", rows_);
  return m;
}

void GateHistory::load_state(const io::Fields& f) {
  if (f.integer("robots") != robots_ || f.integer("steps") != steps_)
    f.fail("robots", std::to_string(robots_) + " robots of " + std::to_string(steps_) + " history steps");
  std::vector<double> head = f.numbers("head", static_cast<size_t>(robots_));
  for (int i = 0; i < robots_; ++i) {
    if (head[static_cast<size_t>(i)] < 0 || head[static_cast<size_t>(i)] >= steps_) f.fail("head", "slots inside the history");
    head_[static_cast<size_t>(i)] = static_cast<int>(head[static_cast<size_t>(i)]);
  }
  rows_ = f.floats("rows", rows_.size());
}

std::vector<GateExpert> load_gate_experts(const std::vector<std::string>& specs) {
  if (specs.empty()) throw BadValue("gate-expert", "expected at least one KIND=POLICY");
  if (static_cast<int>(specs.size()) > kMaxExperts)
    throw BadValue("gate-expert", "expected at most " + std::to_string(kMaxExperts) + " experts");
  std::vector<GateExpert> out;
  for (const std::string& spec : specs) {
    auto [kind, path] = parse_expert_spec(spec);
    for (const GateExpert& e : out)
      if (e.kind == kind) throw BadValue("gate-expert", terrain::kind_name(kind), "given twice");
    GateExpert e;
    e.kind = kind;
    e.source = path;
    e.policy = read_policy(path);
    e.bytes = io::read_whole_file(path, "the expert policy");
    if (!out.empty()) check_same_setup(*e.policy, *out.front().policy, "the first expert");
    out.push_back(std::move(e));
  }
  return out;
}

io::Map gate_map(const GateLayout& layout, const std::vector<GateExpert>& experts, bool normalize_obs,
                 const nn::RunningNormalizer& normalizer, const nn::Mlp& actor, const std::vector<float>& action_std,
                 const io::Map& training) {
  io::Map m;
  m.put("layout", layout.to_map());
  std::vector<io::Map> list;
  for (const GateExpert& e : experts) {
    io::Map x;
    x.put("kind", terrain::kind_name(e.kind)).put("source", e.source);
    x.put("policy", std::vector<char>(e.bytes.begin(), e.bytes.end()));
    list.push_back(x);
  }
  m.put("experts", list);
  m.put("normalize_obs", normalize_obs).put("normalizer", normalizer.to_map());
  m.put("actor", actor.to_map()).put("action_std", action_std);
  m.put("training", training);
  return m;
}

std::shared_ptr<const Gate> read_gate(const std::string& path) {
  auto g = std::make_shared<Gate>();
  g->path = path;
  io::Reader in(path, kGateFormat, kGateMajor);
  const io::Fields& f = in.header();
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  try {
    g->layout = GateLayout::from_fields(f.map("layout"));
    const std::vector<io::Fields> experts = f.maps("experts");
    if (experts.size() != static_cast<size_t>(g->layout.experts))
      f.fail("experts", std::to_string(g->layout.experts) + " experts, as the layout says");
    for (size_t i = 0; i < experts.size(); ++i) {
      const io::Fields& x = experts[i];
      GateExpert e;
      try {
        e.kind = terrain::parse_kind(x.string("kind"));
      } catch (const UsageError&) {
        x.fail("kind", "a terrain kind's name");
      }
      e.source = x.string("source");
      const msgpack::object& bin = x.get("policy");
      if (bin.type != msgpack::type::BIN) x.fail("policy", "the expert's policy file as bytes");
      e.bytes.assign(bin.via.bin.ptr, bin.via.bin.size);
      e.policy = read_policy_bytes(e.bytes, in.name() + ": expert " + terrain::kind_name(e.kind),
                                   base_dir.empty() ? "." : base_dir);
      for (const GateExpert& o : g->experts)
        if (o.kind == e.kind) x.fail("kind", "each kind once (" + terrain::kind_name(e.kind) + " is there twice)");
      if (!g->experts.empty()) check_same_setup(*e.policy, *g->experts.front().policy, "the first expert");
      g->experts.push_back(std::move(e));
    }
    g->normalize_obs = f.boolean("normalize_obs");
    g->normalizer = nn::RunningNormalizer::from_fields(f.map("normalizer"), g->normalize_obs);
    if (g->normalizer.dim() != task::kObsSize) f.fail("normalizer", "a normaliser of one observation (52 values)");
    nn::Mlp actor = nn::Mlp::from_fields(f.map("actor"));
    if (actor.inputs() != g->layout.feature_rows() || actor.outputs() != g->layout.experts)
      f.fail("actor", "a network of " + std::to_string(g->layout.feature_rows()) + " inputs and " +
                          std::to_string(g->layout.experts) + " outputs, as the layout says");
    g->actor_spec = actor.spec();
    g->actor_params.assign(actor.params(), actor.params() + actor.param_count());
    g->action_std = f.floats("action_std", task::kActionSize);
  } catch (const UsageError& e) {
    throw Error(in.name() + ": " + e.what());
  }
  if (in.next() != nullptr) throw Error(in.name() + ": expected a single-object gate file, found more records");
  g->setup = g->experts.front().policy->setup;
  g->setup.name = std::filesystem::path(path).stem().string();
  return g;
}

}  // namespace wh::control
