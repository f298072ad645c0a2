// The gate file: its layout, its experts (loaded, checked and embedded), written and read here.
#include "control/gate.hpp"

#include <algorithm>

#include <cstring>
#include <filesystem>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/input_file.hpp"
#include "io/stream.hpp"
#include "nn/serial.hpp"
#include "task/observation.hpp"

namespace wh::control {

namespace {
constexpr int kMaxExperts = 16;

}  // namespace

int GateLayout::input_rows() const { return feature_rows() + experts * task::kActionSize; }

void GateLayout::validate(const std::string& context) const {
  if (experts < 1 || experts > kMaxExperts)
    throw UsageError(context + ": expected 1 to " + std::to_string(kMaxExperts) + " experts, got " + std::to_string(experts));
  history().validate(context);
}

io::Map GateLayout::to_map() const {
  io::Map m;
  m.put("experts", experts).put("frames", frames).put("stride", stride);
  return m;
}

GateLayout GateLayout::from_fields(const io::Fields& f) {
  GateLayout l;
  l.experts = nn::read_size(f, "experts", kMaxExperts);
  const FrameLayout h = FrameLayout::from_fields(f);
  l.frames = h.frames;
  l.stride = h.stride;
  return l;
}

std::vector<GateExpert> load_gate_experts(const std::vector<std::string>& specs, const char* flag) {
  if (specs.empty()) throw BadValue(flag, "expected at least one KIND=POLICY");
  if (static_cast<int>(specs.size()) > kMaxExperts)
    throw BadValue(flag, "expected at most " + std::to_string(kMaxExperts) + " experts");
  std::vector<GateExpert> out;
  for (const std::string& spec : specs) {
    auto [kind, path] = parse_expert_spec(spec);
    for (const GateExpert& e : out)
      if (e.kind == kind) throw BadValue(flag, terrain::kind_name(kind), "given twice");
    GateExpert e;
    e.kind = kind;
    e.source = path;
    e.policy = read_policy(path);
    if (e.policy->student)
      throw BadValue(flag, path, "is a student policy (it keeps its own history); give terrain experts");
    e.bytes = io::read_whole_file(path, "the expert policy");
    if (!out.empty()) check_same_setup(*e.policy, *out.front().policy, "the first expert");
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<GateExpert> replace_gate_experts(std::vector<GateExpert> experts, std::vector<GateExpert> replacements,
                                             const char* flag) {
  for (GateExpert& r : replacements) {
    auto it = std::find_if(experts.begin(), experts.end(), [&](const GateExpert& e) { return e.kind == r.kind; });
    if (it == experts.end())
      throw BadValue(flag, terrain::kind_name(r.kind), "the gate has no expert of this kind to replace");
    check_same_setup(*r.policy, *experts.front().policy, "the gate's first expert");
    *it = std::move(r);
  }
  return experts;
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

std::string fine_tuned_expert_bytes(const GateExpert& expert, const nn::Mlp& actor, const io::Map& fine_tuned) {
  std::size_t offset = 0;
  const msgpack::object_handle oh = msgpack::unpack(expert.bytes.data(), expert.bytes.size(), offset);
  const msgpack::object& file = oh.get();
  if (file.type != msgpack::type::MAP) throw Error(expert.source + ": not a policy file to retrain");
  io::Map out;
  for (uint32_t i = 0; i < file.via.map.size; ++i) {
    const msgpack::object_kv& kv = file.via.map.ptr[i];
    if (kv.key.type != msgpack::type::STR) throw Error(expert.source + ": a policy file's keys are strings");
    const std::string_view key(kv.key.via.str.ptr, kv.key.via.str.size);
    if (key == "actor") {
      out.put(key, actor.to_map());
    } else if (key == "training" && kv.val.type == msgpack::type::MAP) {
      io::Map training;
      for (uint32_t j = 0; j < kv.val.via.map.size; ++j) {
        const msgpack::object_kv& t = kv.val.via.map.ptr[j];
        if (t.key.type != msgpack::type::STR) throw Error(expert.source + ": a policy file's keys are strings");
        const std::string_view name(t.key.via.str.ptr, t.key.via.str.size);
        if (name != "fine_tuned") training.put(name, t.val);  // a second fine-tune says only how it was made
      }
      training.put("fine_tuned", fine_tuned);
      out.put(key, training);
    } else {
      out.put(key, kv.val);
    }
  }
  return out.bytes();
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
