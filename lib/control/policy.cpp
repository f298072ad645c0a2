// The policy file, written and read here, and the controller that runs it (a student with its own history).
#include "control/policy.hpp"

#include <cstring>
#include <filesystem>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/stream.hpp"
#include "nn/serial.hpp"
#include "robot/wheely.hpp"
#include "task/observation.hpp"
#include "task/robot_file.hpp"
#include "task/settings.hpp"

namespace wh::control {

namespace {

// Checks that field `key` is exactly the list of names `want`, in order.
template <typename Names>
void expect_names(const io::Fields& f, std::string_view key, const Names& want, const char* what) {
  const msgpack::object& o = f.get(key);
  const std::string expected = std::string("the ") + std::to_string(want.size()) + " " + what + " of this version";
  if (o.type != msgpack::type::ARRAY || o.via.array.size != want.size()) f.fail(key, expected);
  for (uint32_t i = 0; i < o.via.array.size; ++i) {
    const msgpack::object& e = o.via.array.ptr[i];
    if (e.type != msgpack::type::STR || std::string_view(e.via.str.ptr, e.via.str.size) != std::string_view(want[i]))
      f.fail(key, expected + " (element " + std::to_string(i) + " should be '" + std::string(want[i]) + "')");
  }
}

}  // namespace

namespace {

// The policy in an open reader; `path` names it, `base_dir` is where its URDF's relative mesh paths start.
std::shared_ptr<const Policy> read_policy_from(io::Reader& in, const std::string& path, const std::string& base_dir) {
  auto p = std::make_shared<Policy>();
  p->path = path;
  const io::Fields& f = in.header();
  try {
    const io::Fields robot = f.map("robot");
    p->urdf = robot.string("urdf");
    robot::Model model = robot::parse_urdf(p->urdf, base_dir.empty() ? "." : base_dir, in.name() + ": robot.urdf");
    if (robot.has("file")) {
      // The robot file it was trained with: its joints, pose and fall bodies over the embedded URDF.
      p->robot_file = robot.string("file");
      model = task::robot_model(task::parse_robot_file(p->robot_file, in.name() + ": robot.file", ""), std::move(model));
    }
    p->setup.model = std::make_shared<const robot::Model>(std::move(model));
    p->setup.sim = task::sim_config_from_fields(f.map("sim"));
    p->setup.task = task::task_config_from_fields(f.map("task"));
    p->setup.sim.validate();
    p->setup.task.validate();
    expect_names(f, "observation_names", task::observation_names(), "observation names");
    expect_names(f, "action_names", robot::wheely_joint_names(), "action names");
    p->normalize_obs = f.boolean("normalize_obs");
    p->normalizer = nn::RunningNormalizer::from_fields(f.map("normalizer"), p->normalize_obs);
    if (p->normalizer.dim() != task::kObsSize)
      f.fail("normalizer", "a normaliser of dimension " + std::to_string(task::kObsSize));
    if (f.has("encoder")) {
      // A student: the history it reads, its convolution over that history and its head.
      p->student = true;
      p->history = FrameLayout::from_fields(f.map("history"));
      p->history.validate(in.name() + ": history");
      const io::Fields enc = f.map("encoder"), head = f.map("actor");
      p->student_spec = nn::ConvMlp::spec_from_fields(enc, head);
      if (p->student_spec.frame_rows != task::kObsSize || p->student_spec.frames != p->history.frames + 1 ||
          p->student_spec.outputs != task::kActionSize)
        f.fail("encoder", "a convolution over the history's " + std::to_string(p->history.frames + 1) +
                              " frames of 52 observations, and a head of 16 outputs");
      nn::ConvMlp net(p->student_spec);
      net.load(enc, head);
      p->student_params.assign(net.params(), net.params() + net.param_count());
      p->actor_spec = net.head().spec();
      p->actor_params.assign(net.head().params(), net.head().params() + net.head().param_count());
    } else {
      nn::Mlp actor = nn::Mlp::from_fields(f.map("actor"));
      if (actor.inputs() != task::kObsSize || actor.outputs() != task::kActionSize)
        f.fail("actor", "a network of " + std::to_string(task::kObsSize) + " inputs and " +
                            std::to_string(task::kActionSize) + " outputs");
      p->actor_spec = actor.spec();
      p->actor_params.assign(actor.params(), actor.params() + actor.param_count());
    }
    if (f.has("action_std")) p->action_std = f.floats("action_std", task::kActionSize);
    if (f.has("training")) {
      const io::Fields t = f.map("training");
      if (const msgpack::object* o = t.find("terrain"); o && o->type == msgpack::type::STR)
        p->trained_on.assign(o->via.str.ptr, o->via.str.size);
    }
  } catch (const UsageError& e) {
    // A setting out of range inside a file is the file's fault, not the command line's.
    throw Error(in.name() + ": " + e.what());
  }
  if (in.next() != nullptr) throw Error(in.name() + ": expected a single-object policy file, found more records");
  p->setup.name = std::filesystem::path(path).stem().string();
  return p;
}

}  // namespace

std::pair<terrain::Kind, std::string> parse_expert_spec(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw BadValue("expert", spec, "expected KIND=POLICY, e.g. stairs-up=stairs-up.policy");
  return {terrain::parse_kind(spec.substr(0, eq)), spec.substr(eq + 1)};
}

void check_same_setup(const Policy& p, const Policy& base, const std::string& base_role) {
  const std::string other = base_role + " " + base.path;
  if (p.urdf != base.urdf) throw Error(p.path + ": the expert was trained on another robot than " + other);
  check_same_drive(p.setup, base.setup, p.path + ": the expert", other);
}

void put_setup(io::Map& m, const std::string& robot_name, const std::string& urdf, const sim::SimConfig& sim,
               const task::TaskConfig& task, const std::string& robot_file) {
  io::Map robot;
  robot.put("name", robot_name);
  robot.put("urdf", urdf);
  if (!robot_file.empty()) robot.put("file", robot_file);
  m.put("robot", robot);
  m.put("sim", task::to_map(sim));
  m.put("task", task::to_map(task));
  const std::vector<std::string> obs_names(task::observation_names().begin(), task::observation_names().end());
  const std::vector<std::string> act_names(robot::wheely_joint_names().begin(), robot::wheely_joint_names().end());
  m.put("observation_names", obs_names);
  m.put("action_names", act_names);
}

io::Map policy_map(const std::string& robot_name, const std::string& urdf, const sim::SimConfig& sim,
                   const task::TaskConfig& task, bool normalize_obs, const nn::RunningNormalizer& normalizer,
                   const nn::Mlp& actor, const std::vector<float>& action_std, const io::Map& training,
                   const nn::ConvMlp* student, const FrameLayout& history, const std::string& robot_file) {
  io::Map m;
  put_setup(m, robot_name, urdf, sim, task, robot_file);
  m.put("normalize_obs", normalize_obs);
  m.put("normalizer", normalizer.to_map());
  if (student) {
    m.put("history", history.to_map());
    m.put("encoder", student->conv_map());
  }
  m.put("actor", actor.to_map());
  m.put("action_std", action_std);
  m.put("training", training);
  return m;
}

std::shared_ptr<const Policy> read_policy(const std::string& path) {
  io::Reader in(path, kPolicyFormat, kPolicyMajor);
  return read_policy_from(in, path, std::filesystem::path(path).parent_path().string());
}

std::shared_ptr<const Policy> read_policy_bytes(const std::string& bytes, const std::string& name,
                                                const std::string& base_dir) {
  std::unique_ptr<io::Reader> in = io::Reader::from_memory(bytes, name, kPolicyFormat, kPolicyMajor);
  return read_policy_from(*in, name, base_dir);
}

PolicyController::PolicyController(std::shared_ptr<const Policy> policy, int max_batch)
    : Controller(policy->setup), policy_(std::move(policy)), max_batch_(std::max(1, max_batch)) {
  if (policy_->student) {
    student_ = nn::ConvMlp(policy_->student_spec);
    std::memcpy(student_.params(), policy_->student_params.data(), policy_->student_params.size() * sizeof(float));
    student_.reserve(1);
    history_ = FrameHistory(policy_->history, 1);
    input_.resize(policy_->history.rows(), 1);
    return;
  }
  actor_ = nn::Mlp(policy_->actor_spec);
  std::memcpy(actor_.params(), policy_->actor_params.data(), policy_->actor_params.size() * sizeof(float));
  actor_.reserve(max_batch_);
  input_.resize(task::kObsSize, max_batch_);
}

io::Map PolicyController::describe() const {
  io::Map m;
  m.put("kind", "policy").put("path", policy_->path).put("trained_on", policy_->trained_on);
  m.put("normalize_obs", policy_->normalize_obs).put("actor_hidden", policy_->actor_spec.hidden);
  m.put("activation", nn::activation_name(policy_->actor_spec.activation));
  if (policy_->student) {
    const nn::ConvMlpSpec& c = policy_->student_spec;
    m.put("history", policy_->history.to_map());
    m.put("encoder", io::Map().put("channels", c.channels).put("kernel", c.kernel).put("stride", c.stride));
  }
  return m;
}

std::unique_ptr<Controller> PolicyController::clone() const {
  return std::make_unique<PolicyController>(policy_, max_batch_);
}

void PolicyController::act(const float* obs, double, float* action) { act_batch(obs, 1, action); }

void PolicyController::act_batch(const float* obs, int count, float* actions) {
  if (policy_->student) {
    if (count != 1) throw Error("policy " + policy_->path + ": a student keeps one robot's history (batch of 1)");
    if (steps_++ == 0) history_.start(0, obs);
    else history_.push(0, obs);
    history_.features(0, policy_->normalize_obs ? &policy_->normalizer : nullptr, input_.data());
    nn::ConstMatrixMap mean = student_.forward(input_);
    std::memcpy(actions, mean.data(), sizeof(float) * static_cast<size_t>(task::kActionSize));
    return;
  }
  if (count < 1 || count > max_batch_)
    throw Error("policy " + policy_->path + ": batch of " + std::to_string(count) + " exceeds its " +
                std::to_string(max_batch_));
  // Row-major environments are column-major (features x environments), the layout the network takes.
  nn::ConstMatrixMap raw(obs, task::kObsSize, count);
  auto x = input_.leftCols(count);
  if (policy_->normalize_obs) policy_->normalizer.normalize(raw, x);
  else x = raw;
  nn::ConstMatrixMap mean = actor_.forward(x);
  std::memcpy(actions, mean.data(), sizeof(float) * static_cast<size_t>(task::kActionSize) * static_cast<size_t>(count));
}

}  // namespace wh::control
