// Evaluation rollouts: seeded episodes on the selected tiles, in parallel, written in episode order.
#include "eval/rollout.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <utility>

#include "control/history.hpp"
#include "core/text.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "robot/wheely.hpp"
#include "sim/batch.hpp"
#include "sim/ground.hpp"
#include "sim/ode_runtime.hpp"
#include "task/goal_env.hpp"
#include "task/observation.hpp"
#include "task/settings.hpp"

namespace wh::eval {

namespace {

// Everything one episode writes, gathered in its thread and written by the main thread in episode order.
struct EpisodeOutput {
  std::deque<io::Map> records;
  std::exception_ptr error;
};

// The labels of the ground under the robot.
struct Label {
  const char* terrain = "flat";
  const char* direction = "none";
  terrain::Kind kind;
  int level = 1;
  int tile = 0;
};

Label label_of(const terrain::Piece& p, double x) {
  const terrain::Kind k = terrain::kind_at(p, x);
  return {terrain::type_name(k.type), terrain::direction_name(k.direction), k, terrain::level_at(p, x), p.index};
}

// Writes a label's fields into a step or history record.
void put_label(io::Map& r, const Label& l) {
  r.put("terrain", l.terrain).put("direction", l.direction).put("terrain_kind", terrain::kind_name(l.kind));
  r.put("level", l.level).put("tile", l.tile);
}


int parse_int(const std::string& item, const std::string& key, const std::string& text) {
  size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(item, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (item.empty() || used != item.size() || v < 0 || v > std::numeric_limits<int>::max())
    throw BadValue(key, text,
                   "expected a comma-separated list of non-negative integers or ranges such as 6,8,10 or 1-5");
  return static_cast<int>(v);
}

// What a whole-course episode is labelled with: the hardest segment's level.
int course_level(const terrain::TerrainSet& set) {
  int level = 1;
  for (const terrain::Piece& p : set.pieces)
    if (p.role != "spawn" && p.role != "end") level = std::max(level, p.level);
  return level;
}

}  // namespace

std::vector<int> parse_int_list(const std::string& text, const std::string& key) {
  std::vector<int> out;
  std::vector<std::string> items = split_list(text);
  // A trailing comma (or no text) is reported below as a malformed list, not as a malformed item.
  if (items.back().empty()) items.pop_back();
  for (const std::string& item : items) {
    const size_t dash = item.find('-', 1);
    if (dash == std::string::npos) {
      out.push_back(parse_int(item, key, text));
    } else {
      const int lo = parse_int(item.substr(0, dash), key, text), hi = parse_int(item.substr(dash + 1), key, text);
      if (hi < lo) throw BadValue(key, item, "a range must run from low to high");
      if (hi - lo > 1000000) throw BadValue(key, item, "range too long");
      for (int v = lo; v <= hi; ++v) out.push_back(v);
    }
  }
  if (out.empty() || (!text.empty() && text.back() == ','))
    throw BadValue(key, text, "expected a comma-separated list of integers such as 6,8,10");
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

uint64_t episode_seed(uint64_t seed, long long episode) {
  return Rng(seed).split(static_cast<uint64_t>(episode)).next_u64();
}

std::vector<EpisodePlan> plan_episodes(const terrain::TerrainSet& set, const RolloutOptions& o) {
  if (o.episodes_per_tile < 1) throw BadValue("episodes-per-tile", "expected at least 1");
  if (set.pieces.empty()) throw Error("terrain: the stream has no tiles or segments");
  std::vector<int> selected;
  if (set.mode == "course") {
    if (!o.levels.empty() || !o.tiles.empty())
      throw BadValue(o.levels.empty() ? "tiles" : "levels",
                     "selects tiles of a grid; this terrain is a course (one world)");
    selected.push_back(0);
  } else {
    const int n = set.tile_count();
    for (int t : o.tiles)
      if (t >= n)
        throw BadValue("tiles", "tile " + std::to_string(t) + " is not in the terrain (tiles 0.." +
                                    std::to_string(n - 1) + ")");
    for (int l : o.levels)
      if (std::none_of(set.pieces.begin(), set.pieces.end(), [&](const terrain::Piece& p) { return p.level == l; }))
        throw BadValue("levels", "level " + std::to_string(l) + " is not in the terrain");
    for (int i = 0; i < n; ++i) {
      const terrain::Piece& p = set.start_piece(i);
      if (!o.tiles.empty() && !std::binary_search(o.tiles.begin(), o.tiles.end(), i)) continue;
      if (!o.levels.empty() && !std::binary_search(o.levels.begin(), o.levels.end(), p.level)) continue;
      selected.push_back(i);
    }
    if (selected.empty())
      throw BadValue("levels", "with " + BadValue::ref("tiles") + ", selects no tile of the terrain");
  }
  std::vector<EpisodePlan> plans;
  for (int tile : selected)
    for (int k = 0; k < o.episodes_per_tile; ++k) {
      EpisodePlan e;
      e.episode = static_cast<long long>(plans.size());
      e.tile = tile;
      e.seed = episode_seed(o.seed, e.episode);
      plans.push_back(e);
    }
  if (o.shards < 1 || o.shard < 0 || o.shard >= o.shards)
    throw BadValue("shard", "expected I/N with 0 <= I < N");
  if (o.shards > 1) {
    std::vector<EpisodePlan> mine;
    for (const EpisodePlan& e : plans)
      if (e.episode % o.shards == o.shard) mine.push_back(e);
    if (mine.empty())
      throw BadValue("shard", std::to_string(o.shard) + "/" + std::to_string(o.shards),
                     "this shard has no episode (" + std::to_string(plans.size()) + " in all)");
    plans = std::move(mine);
  }
  return plans;
}

io::Map header_args(const io::Map& args) {
  msgpack::sbuffer buf;
  args.pack_into(buf);
  const msgpack::object_handle oh = msgpack::unpack(buf.data(), buf.size());
  io::Map out;
  const msgpack::object_map& m = oh.get().via.map;
  for (uint32_t i = 0; i < m.size; ++i) {
    const std::string_view key(m.ptr[i].key.via.str.ptr, m.ptr[i].key.via.str.size);
    if (key == "threads" || key == "obs-in") continue;
    // The engine's flags only when they ask for another engine: an ODE run's header is what it always was.
    const msgpack::object& v = m.ptr[i].val;
    const bool text = v.type == msgpack::type::STR;
    const std::string_view value = text ? std::string_view(v.via.str.ptr, v.via.str.size) : std::string_view();
    if ((key == "engine" && text && value == "ode") || (key == "mujoco" && text && value.empty())) continue;
    out.put(key, v);
  }
  return out;
}

task::TaskConfig rollout_task_config(const control::Controller& c, const RolloutOptions& o) {
  task::TaskConfig t = c.setup().task;
  if (o.episode_length > 0) t.episode_length_s = o.episode_length;
  if (!o.domain_randomization) {
    // As legged_gym's play(): the robot as built, on the nominal friction, with clean sensors.
    t.randomize_friction = false;
    t.randomize_base_mass = false;
    t.obs_noise = t.obs_noise_gaussian = false;
    t.push_robots = t.push_impulse = false;
    t.hardware = task::TaskConfig::Hardware{};
  }
  task::copy_task_settings(o.perturbations, t, o.perturbations_given);
  if (o.friction_range) {
    t.randomize_friction = true;
    t.friction_min = (*o.friction_range)[0];
    t.friction_max = (*o.friction_range)[1];
  }
  if (o.added_mass_range) {
    t.randomize_base_mass = true;
    t.added_mass_min = (*o.added_mass_range)[0];
    t.added_mass_max = (*o.added_mass_range)[1];
  }
  t.random_start_time = false;
  t.validate();
  if (o.engine == sim::Engine::Mujoco) {
    // MuJoCo's world has no delay line, lag, actuator scales or joint friction yet (sim::MujocoWorld); the IMU's
    // biases and the pushes are the task's and act in either engine. Refused, so that no table reads as perturbed.
    const task::TaskConfig::Hardware& h = t.hardware;
    const std::pair<const char*, bool> unmodelled[] = {
        {"latency-max", h.latency_max > 0},         {"action-lag-max", h.action_lag_max > 0},
        {"motor-strength-error", h.motor_strength_error > 0}, {"kp-error", h.kp_error > 0},
        {"kd-error", h.kd_error > 0},                {"joint-friction-max", h.joint_friction_max > 0},
        {"joint-damping-max", h.joint_damping_max > 0}};
    for (const auto& [name, on] : unmodelled) {
      if (!on) continue;
      const bool given = std::find(o.perturbations_given.begin(), o.perturbations_given.end(), name) !=
                         o.perturbations_given.end();
      throw UsageError(std::string("--engine mujoco does not model ") +
                       (given ? std::string("--") + name : std::string("the controller's ") + name +
                                                              " (kept by --domain-randomization)") +
                       " yet");
    }
  }
  return t;
}

namespace {

// Runs one episode and gathers its records.
class EpisodeRunner {
 public:
  EpisodeRunner(const terrain::TerrainSet& set, const std::vector<const terrain::Piece*>& world,
                std::shared_ptr<const sim::Ground> ground, const sim::SimConfig& sim, const task::TaskConfig& task,
                const RolloutOptions& o)
      : set_(set), world_(world), ground_(std::move(ground)), sim_(sim), task_(task), o_(o) {
    const double dt = sim.control_dt();
    if (o.history_every > 0) {
      history_ = control::ObsHistory(static_cast<int>(std::max<long long>(1, std::llround(o.history / dt))),
                                     task::kObsSize);
      every_ = std::max<long long>(1, std::llround(o.history_every / dt));
    }
  }

  void run(const EpisodePlan& plan, control::Controller& controller, const std::string& name, EpisodeOutput& out) {
    task::GoalEnv env(controller.setup().model, sim_, task_, plan.seed, o_.engine, o_.mujoco);
    const terrain::Piece& start = set_.start_piece(plan.tile);
    const bool course = set_.mode == "course";
    const int level = course ? course_level(set_) : start.level;
    env.reset(start, ground_, level);
    controller.reset();
    const sim::State& s = env.sim().state();
    const std::array<double, 3> spawn = s.base_pos;
    std::array<float, task::kActionSize> action{};
    std::vector<double> action_d(task::kActionSize);
    task::EndReason reason = task::EndReason::None;
    for (;;) {
      const float* obs = env.observation();
      const terrain::Piece& under = piece_under(world_, s.base_pos[0], s.base_pos[1]);
      if (every_ > 0) push_history(plan, env, obs, under, out);
      controller.see_ground(terrain::kind_at(under, s.base_pos[0]));
      controller.act(obs, s.t, action.data());
      const task::StepResult r = env.step(action.data());
      if (!o_.summary_only) {
        for (int k = 0; k < task::kActionSize; ++k) action_d[k] = action[k];
        controller.annotate_step(write_step(plan, env, action_d, out));
      }
      if (r.done) {
        reason = r.reason;
        break;
      }
    }
    const task::EpisodeStats& st = env.episode();
    io::Map& e = out.records.emplace_back();
    const double steps = static_cast<double>(std::max<long long>(1, st.steps));
    e.put("kind", "episode").put("episode", plan.episode).put("controller", name);
    if (course) {
      e.put("terrain", "course").put("direction", "none").put("course", set_.course);
    } else if (set_.mode == "courses") {
      e.put("terrain", "course").put("direction", "none");
      if (static_cast<size_t>(plan.tile) < set_.tile_courses.size())
        e.put("course", set_.tile_courses[static_cast<size_t>(plan.tile)]);
    } else {
      e.put("terrain", terrain::type_name(start.type)).put("direction", terrain::direction_name(start.direction));
      e.put("terrain_kind", terrain::kind_name({start.type, start.direction}));
    }
    e.put("level", level).put("tile", plan.tile).put("seed", plan.seed);
    e.put("success", st.success).put("fell", st.fell).put("timeout", st.timeout);
    e.put("end", task::end_reason_name(reason));
    e.put("duration", st.duration).put("steps", st.steps);
    e.put("start_distance", st.start_distance).put("distance_covered", st.distance_covered());
    e.put("final_distance", st.final_distance);
    e.put("mean_speed", st.speed_sum / steps).put("max_speed", st.max_speed);
    e.put("energy", st.energy).put("mean_torque", st.torque_sum / steps);
    e.put("reward", st.reward);
    e.put("spawn", spawn).put("goal", start.goal.center).put("final_pos", s.base_pos);
    e.put("friction", env.sim().friction()).put("added_mass", env.sim().added_base_mass());
    controller.annotate_episode(e);
  }

 private:
  // Writes the step record of the state just reached and returns it (for the controller's fields).
  io::Map& write_step(const EpisodePlan& plan, const task::GoalEnv& env, const std::vector<double>& action,
                      EpisodeOutput& out) const {
    const sim::State& s = env.sim().state();
    const Label l = label_of(piece_under(world_, s.base_pos[0], s.base_pos[1]), s.base_pos[0]);
    io::Map& r = out.records.emplace_back();
    r.put("kind", "step").put("episode", plan.episode).put("t", s.t).put("step", s.step);
    put_label(r, l);
    r.put("base_pos", s.base_pos).put("base_quat", s.base_quat);
    r.put("base_lin_vel", s.base_lin_vel).put("base_ang_vel", s.base_ang_vel);
    r.put("joint_pos", s.joint_pos).put("joint_vel", s.joint_vel).put("joint_torque", s.joint_torque);
    r.put("power", s.power).put("energy", s.energy).put("action", action);
    return r;
  }

  // Adds the observation the controller is about to act on; writes a window when one is due.
  void push_history(const EpisodePlan& plan, const task::GoalEnv& env, const float* obs, const terrain::Piece& under,
                    EpisodeOutput& out) {
    const double x = env.sim().state().base_pos[0];
    history_.push(obs, terrain::kind_index(terrain::kind_at(under, x)));
    if (!history_.full() || history_.count() % every_ != 0) return;
    const float* window = history_.window();
    const size_t size = static_cast<size_t>(history_.steps()) * static_cast<size_t>(history_.obs_size());
    io::Map& r = out.records.emplace_back();
    r.put("kind", "history").put("episode", plan.episode).put("t", env.sim().state().t);
    put_label(r, label_of(under, x));
    r.put("uniform", history_.uniform()).put("steps", history_.steps()).put("obs_size", history_.obs_size());
    r.put("obs", std::vector<float>(window, window + size));
  }

  const terrain::TerrainSet& set_;
  const std::vector<const terrain::Piece*>& world_;
  std::shared_ptr<const sim::Ground> ground_;
  const sim::SimConfig& sim_;
  const task::TaskConfig& task_;
  const RolloutOptions& o_;
  control::ObsHistory history_;
  long long every_ = 0;  // control steps between history windows (0: none)
};

}  // namespace

sim::SimConfig with_physics_dt(sim::SimConfig sim, double physics_dt) {
  if (physics_dt == 0) return sim;
  const double control_dt = sim.control_dt();
  const long long decimation = std::isfinite(physics_dt) && physics_dt > 0 ? std::llround(control_dt / physics_dt) : 0;
  // The control period must stay exactly what the policy was trained at: only whole divisions of it.
  if (decimation < 1 || decimation > 1000 ||
      std::abs(static_cast<double>(decimation) * physics_dt - control_dt) > 1e-9 * control_dt) {
    throw BadValue("physics-dt", number_text(physics_dt), "expected the control period " + number_text(control_dt) +
                                                              " s divided by a whole number from 1 to 1000");
  }
  sim.dt = physics_dt;
  sim.decimation = static_cast<int>(decimation);
  return sim;
}

long long run_rollout(const terrain::TerrainSet& set, const control::Controller& controller, const RolloutOptions& o,
                      io::Writer& out, const io::Map& args, const std::string& producer) {
  if (o.threads < 0 || o.threads > kMaxThreads)
    throw BadValue("threads", std::to_string(o.threads),
                   "expected 0 (every core) to " + std::to_string(kMaxThreads));
  if (o.history_every < 0 || !std::isfinite(o.history_every))
    throw BadValue("history-every", "expected 0 or more seconds");
  if (o.history_every > 0 && !(o.history > 0 && std::isfinite(o.history)))
    throw BadValue("history", "expected a positive number of seconds");
  if (o.episode_length < 0 || !std::isfinite(o.episode_length))
    throw BadValue("episode-length", "expected a number of seconds (0: the controller's own)");
  const std::vector<EpisodePlan> plans = plan_episodes(set, o);
  const int threads = o.threads > 0 ? o.threads : std::max(1, omp_get_max_threads());
  const control::Setup& setup = controller.setup();
  if (threads > 1 && setup.model->has_meshes())
    throw BadValue("threads", std::to_string(threads),
                   setup.model->path + " has mesh collision shapes, which cannot be simulated in several threads: use 1");
  sim::SimConfig sim = with_physics_dt(setup.sim, o.physics_dt);
  sim.validate();
  sim.solver = sim::resolve_solver(sim.solver, threads);
  const task::TaskConfig task = rollout_task_config(controller, o);
  sim::ode::ensure_initialized();

  // One ground per world used, built here (so that bad terrain fails before any output), for the first thread.
  // Every other thread builds its own copies: worlds built and stepped in several threads at once on one shared
  // heightfield ground did not reproduce their episodes from run to run (box grounds did).
  std::map<int, std::shared_ptr<const sim::Ground>> grounds;
  std::map<int, std::vector<const terrain::Piece*>> worlds;
  for (const EpisodePlan& p : plans) {
    if (grounds.count(p.tile)) continue;
    worlds[p.tile] = set.world(p.tile);
    grounds[p.tile] = sim::Ground::from_pieces(worlds[p.tile], sim.floor_depth);
  }

  io::StreamHeader h;
  h.format = kRolloutFormat;
  h.version_major = kRolloutMajor;
  h.version_minor = kRolloutMinor;
  h.producer = producer;
  h.args = header_args(args);
  h.extra.put("controller", controller.name());
  h.extra.put("controller_settings", controller.describe());
  h.extra.put("joint_names", robot::joint_map(*setup.model).names);  // as the model spells them
  std::vector<std::string> obs_names(task::observation_names().begin(), task::observation_names().end());
  h.extra.put("observation_names", obs_names);
  h.extra.put("observation_layout", task::to_map(task::observation_layout(task)));
  h.extra.put("terrain", terrain::header_extra(set));
  h.extra.put("seed", o.seed);
  h.extra.put("episodes", static_cast<long long>(plans.size())).put("episodes_per_tile", o.episodes_per_tile);
  if (o.shards > 1) h.extra.put("shard", o.shard).put("shards", o.shards);
  h.extra.put("control_dt", sim.control_dt()).put("episode_length", task.episode_length_s);
  h.extra.put("robot", setup.model->name);
  h.extra.put("sim", task::to_map(sim)).put("task", task::to_map(task));
  if (o.engine != sim::Engine::Ode) {
    // ODE streams carry no engine field (ODE is the default); another engine's names itself and its settings.
    h.extra.put("engine", sim::engine_name(o.engine)).put("engine_version", sim::engine_version(o.engine));
    h.extra.put("engine_settings", sim::mujoco_settings_text(o.mujoco));
  }
  out.write_header(h);

  std::vector<std::unique_ptr<control::Controller>> controllers;
  for (int i = 0; i < threads; ++i) controllers.push_back(controller.clone());
  std::vector<std::map<int, std::shared_ptr<const sim::Ground>>> thread_grounds(static_cast<size_t>(threads));
  thread_grounds[0] = grounds;
  // A wave of a few episodes per thread: records wait in memory only until their wave is written.
  const size_t wave = static_cast<size_t>(threads) * 4;
  for (size_t first = 0; first < plans.size(); first += wave) {
    const size_t count = std::min(wave, plans.size() - first);
    std::vector<EpisodeOutput> outputs(count);
#pragma omp parallel num_threads(threads)
    {
      sim::ode::ensure_thread();
      control::Controller& mine = *controllers[static_cast<size_t>(omp_get_thread_num())];
      auto& my_grounds = thread_grounds[static_cast<size_t>(omp_get_thread_num())];
#pragma omp for schedule(static, 1)
      for (long i = 0; i < static_cast<long>(count); ++i) {
        const EpisodePlan& plan = plans[first + static_cast<size_t>(i)];
        EpisodeOutput& eo = outputs[static_cast<size_t>(i)];
        try {
          std::shared_ptr<const sim::Ground>& ground = my_grounds[plan.tile];
          if (!ground) ground = sim::Ground::from_pieces(worlds.at(plan.tile), sim.floor_depth);
          EpisodeRunner runner(set, worlds.at(plan.tile), ground, sim, task, o);
          runner.run(plan, mine, controller.name(), eo);
        } catch (...) {
          eo.error = std::current_exception();
        }
      }
    }
    for (EpisodeOutput& eo : outputs) {
      if (eo.error) std::rethrow_exception(eo.error);
      for (const io::Map& r : eo.records) out.write(r);
      eo.records.clear();
    }
  }
  return static_cast<long long>(plans.size());
}

}  // namespace wh::eval
