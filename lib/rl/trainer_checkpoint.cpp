// The checkpoint codec of the training loop: everything a run needs to continue exactly where it stopped
// (networks, optimiser, normaliser, generators, curriculum, histories and every robot's physical state), written
// and read here, each field read back checked against the run that resumes.
#include <cstdio>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "core/limits.hpp"
#include "io/stream.hpp"
#include "rl/trainer.hpp"
#include "robot/urdf.hpp"
#include "task/privileged.hpp"
#include "task/robot_file.hpp"
#include "task/settings.hpp"

namespace wh::rl {

namespace {

// Checks that a checkpoint's settings map (sim or task) is the run's, naming the first setting that differs.
void check_same_settings(const io::Fields& f, const char* key, const io::Map& run) {
  const std::string bytes = run.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  const msgpack::object& want = oh.get();
  const msgpack::object& got = f.get(key);
  if (got.type != msgpack::type::MAP) f.fail(key, "a map of settings");
  for (uint32_t i = 0; i < want.via.map.size; ++i) {
    const msgpack::object_kv& kv = want.via.map.ptr[i];
    const std::string_view name(kv.key.via.str.ptr, kv.key.via.str.size);
    const msgpack::object* have = nullptr;
    for (uint32_t j = 0; j < got.via.map.size && !have; ++j) {
      const msgpack::object& k = got.via.map.ptr[j].key;
      if (k.type == msgpack::type::STR && std::string_view(k.via.str.ptr, k.via.str.size) == name)
        have = &got.via.map.ptr[j].val;
    }
    if (have && *have == kv.val) continue;
    std::string was = "absent", now;
    if (have) io::to_json(*have, was = "");
    io::to_json(kv.val, now);
    f.fail(key, "this run's settings, but its " + std::string(name) + " is " + was + " and this run's " + now +
                    " (resume with the settings the run was started with)");
  }
}

}  // namespace

io::Map Trainer::checkpoint_map() const {
  io::Map m = policy_map();
  m.put("iteration", iteration_);
  m.put("samples_total", samples_);
  m.put("actor_critic", ac_->to_map());
  m.put("ppo", ppo_->state_to_map());
  auto st = rng_.state();
  m.put("rng", std::vector<uint64_t>(st.begin(), st.end()));
  m.put("envs", venv_->save_state());
  if (uses_history()) m.put(trains_gate() ? "gate_history" : "history_state", history_.save_state());  // "history" is a student's layout
  if (opt_.distill_gate) m.put("teacher_history_state", teacher_history_.save_state());
  if (opt_.privileged_critic) m.put("privileged_normalizer", privileged_normalizer_.to_map());
  std::vector<io::Map> window;
  for (const auto& e : window_) {
    io::Map w;
    if (venv_->grid_count() > 1) w.put("grid", e.grid);
    w.put("success", e.success).put("reward", e.reward).put("length", e.length).put("level", e.level);
    w.put("terms", std::vector<double>(e.terms.begin(), e.terms.end()));
    window.push_back(w);
  }
  m.put("window", window);
  if (comm_->size() > 1) {
    // Every other rank's own robots and generator, as msgpack maps in byte strings, rank after rank.
    io::Map local;
    local.put("rng", std::vector<uint64_t>(st.begin(), st.end()));
    local.put("envs", venv_->save_state());
    std::vector<std::string> all = comm_->all_gather_bytes(local.bytes());
    std::vector<std::vector<char>> others;
    for (size_t r = 1; r < all.size(); ++r) others.emplace_back(all[r].begin(), all[r].end());
    m.put("processes", comm_->size());
    m.put("rank_states", others);
  }
  return m;
}

void Trainer::load_rank_state(const io::Fields& f) {
  const msgpack::object& rng_obj = f.get("rng");
  if (rng_obj.type != msgpack::type::ARRAY || rng_obj.via.array.size != 4) f.fail("rng", "four unsigned 64-bit integers");
  std::array<uint64_t, 4> s{};
  for (int i = 0; i < 4; ++i) {
    const msgpack::object& o = rng_obj.via.array.ptr[i];
    if (o.type != msgpack::type::POSITIVE_INTEGER) f.fail("rng", "four unsigned 64-bit integers");
    s[i] = o.via.u64;
  }
  rng_.set_state(s);
  venv_->load_state(f.map("envs"));
  if (uses_history()) history_.load_state(f.map(trains_gate() ? "gate_history" : "history_state"));
  if (opt_.distill_gate) teacher_history_.load_state(f.map("teacher_history_state"));
}

void Trainer::load_checkpoint(const io::Fields& f) {
  // Every field is checked against this run: a checkpoint of another robot, terrain or settings must not resume.
  const int64_t iteration = f.integer("iteration");
  if (iteration < 0 || iteration > kMaxIterations)
    f.fail("iteration", "a count of iterations in [0, " + std::to_string(kMaxIterations) + "], got " +
                            std::to_string(iteration));
  const int64_t samples = f.integer("samples_total");
  if (samples < 0) f.fail("samples_total", "a count of samples >= 0, got " + std::to_string(samples));
  if (f.map("robot").string("urdf") != urdf_xml_)
    f.fail("robot", "the robot of this run: the checkpoint was made with another URDF (robot '" +
                        f.map("robot").string("name") + "'; resume with the --robot the run was started with)");
  if (const io::Fields robot = f.map("robot");
      (robot.has("file") ? robot.string("file") : std::string()) != robot_file_text()) {
    // Another robot file's text (or none: a checkpoint made before robot files) is refused unless it drives the
    // URDF alike: the same joints, pose and fall bodies.
    robot::Model theirs = robot::parse_urdf(urdf_xml_, ".", f.context() + ": robot.urdf");
    if (robot.has("file"))
      theirs = task::robot_model(task::parse_robot_file(robot.string("file"), f.context() + ": robot.file", ""),
                                 std::move(theirs));
    if (!task::same_drive(theirs, *model_))
      f.fail("robot", "the robot of this run: the checkpoint was made with another robot file (resume with the "
                      "--robot the run was started with)");
  }
  const io::Fields training = f.map("training");
  std::vector<std::string> grids{training.string("terrain")};
  if (const msgpack::object* list = training.find("terrains")) {
    if (list->type != msgpack::type::ARRAY) training.fail("terrains", "a list of terrain kinds");
    grids.clear();
    for (uint32_t i = 0; i < list->via.array.size; ++i) {
      const msgpack::object& o = list->via.array.ptr[i];
      if (o.type != msgpack::type::STR) training.fail("terrains", "a list of terrain kinds");
      grids.emplace_back(o.via.str.ptr, o.via.str.size);
    }
  }
  if (grids != terrain_labels_) {
    auto join = [](const std::vector<std::string>& v) {
      std::string out;
      for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
      return out;
    };
    f.fail("training", "the terrain grids of this run (" + join(terrain_labels_) + "), but it was made on the grids " +
                           join(grids) + " (resume with the -t grids the run was started with)");
  }
  const msgpack::object& seed = training.get("seed");
  if (seed.type != msgpack::type::POSITIVE_INTEGER || seed.via.u64 != opt_.seed)
    f.fail("training", "this run's --seed " + std::to_string(opt_.seed) + ", but it was made with another seed");
  check_same_settings(f, "sim", task::to_map(sim_cfg_));
  check_same_settings(f, "task", task::to_map(task_cfg_));
  if (f.has("privileged_normalizer") != opt_.privileged_critic)
    f.fail("privileged_normalizer", std::string("a run ") + (opt_.privileged_critic ? "with" : "without") +
                                        " --privileged-critic, as this one (resume with the flags the run was started with)");
  iteration_ = static_cast<int>(iteration);
  samples_ = samples;
  ActorCritic loaded = ActorCritic::from_fields(f.map("actor_critic"));
  ac_->copy_params_from(loaded);
  ppo_->load_state(f.map("ppo"));
  normalizer_ = nn::RunningNormalizer::from_fields(f.map("normalizer"));
  if (opt_.privileged_critic) {
    privileged_normalizer_ = nn::RunningNormalizer::from_fields(f.map("privileged_normalizer"));
    if (privileged_normalizer_.dim() != task::kPrivilegedSize)
      f.fail("privileged_normalizer", std::to_string(task::kPrivilegedSize) + " privileged values' statistics");
  }
  const int64_t processes = f.has("processes") ? f.integer("processes") : 1;
  if (processes != comm_->size())
    f.fail("processes", std::to_string(comm_->size()) + " process" + (comm_->size() == 1 ? "" : "es") +
                            " (the checkpoint was made by " + std::to_string(processes) + "; resume with as many)");
  if (comm_->rank() == 0) {
    load_rank_state(f);
  } else {
    const msgpack::object& states = f.get("rank_states");
    if (states.type != msgpack::type::ARRAY || states.via.array.size != static_cast<uint32_t>(comm_->size() - 1))
      f.fail("rank_states", "one state for each process after the first");
    const msgpack::object& mine = states.via.array.ptr[comm_->rank() - 1];
    if (mine.type != msgpack::type::BIN) f.fail("rank_states", "byte strings");
    msgpack::object_handle h = msgpack::unpack(mine.via.bin.ptr, mine.via.bin.size);
    load_rank_state(io::Fields(h.get(), f.context() + ": rank_states[" + std::to_string(comm_->rank() - 1) + "]"));
  }
  window_.clear();
  for (const io::Fields& w : f.maps("window")) {
    EpisodeRecord e{};
    e.grid = w.has("grid") ? static_cast<int>(w.integer("grid")) : 0;
    if (e.grid < 0 || e.grid >= venv_->grid_count()) w.fail("grid", "a terrain grid of this run");
    e.success = w.boolean("success");
    e.reward = w.number("reward");
    e.length = w.number("length");
    e.level = w.number("level");
    std::vector<double> terms = w.numbers("terms", task::kTermCount);
    for (int k = 0; k < task::kTermCount; ++k) e.terms[k] = terms[k];
    window_.push_back(e);
  }
}

}  // namespace wh::rl
