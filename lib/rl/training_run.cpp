// The training run: ppo-train's whole job (warm start or resume, the loop, the log, checkpoints, stopping on a signal).
#include "rl/training_run.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <cstdio>
#include <memory>
#include <optional>

#include "control/gate.hpp"
#include "control/policy.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "io/input_file.hpp"
#include "io/stream.hpp"
#include "robot/model.hpp"
#include "task/robot_file.hpp"
#include "task/settings.hpp"
#include "terrain/terrain.hpp"

namespace wh::rl {

namespace {

// A grid's name in the log: its kind, and what tells a kind's other grids apart: junction tiles
// ("stairs-up/junctions") and levels that do not start at the table's first ("stairs-up/11-20", past Table II).
std::string grid_label(const terrain::TerrainSet& set) {
  if (set.pieces.empty()) return "none";
  std::string label = set.mode == "courses" ? "courses" : terrain::kind_name({set.pieces[0].type, set.pieces[0].direction});
  if (!set.approaches.empty()) label += "/junctions";
  int lowest = set.pieces[0].level, highest = lowest;
  for (const terrain::Piece& p : set.pieces) {
    lowest = std::min(lowest, p.level);
    highest = std::max(highest, p.level);
  }
  if (lowest != 1) label += "/" + std::to_string(lowest) + "-" + std::to_string(highest);
  return label;
}

}  // namespace

int run_training(const TrainingRunOptions& o, const std::string& program, const std::string& producer,
                 const io::Map& args, Comm& comm) {
  const bool lead = comm.rank() == 0;  // writes the policy, the log and the checkpoints
  // A resumed log goes on from the old one's first bytes: they must be this run's log up to its checkpoint (checked
  // before anything is built, and its checksum kept for the checkpoints to come).
  std::optional<uint32_t> resumed_log_checksum;
  if (!o.resume.empty() && !o.log.empty() && lead)
    resumed_log_checksum = io::check_log_to_resume(o.log, o.json, o.resume);
  robot::LoadOptions no_meshes;  // thread-parallel simulation
  no_meshes.allow_meshes = false;
  // A bare URDF is read first, as before robot files, so that a missing one says "cannot read".
  const bool bare = std::filesystem::path(o.robot).extension() == ".urdf";
  std::string urdf = bare ? io::read_whole_file(o.robot, "the robot description") : std::string();
  auto model = std::make_shared<const robot::Model>(task::load_robot(o.robot, no_meshes));
  if (!bare) urdf = io::read_whole_file(model->path, "the robot description");
  std::vector<std::shared_ptr<const terrain::TerrainSet>> terrains;
  std::vector<std::string> labels;
  int stdin_uses = 0;
  for (const std::string& path : o.terrains) {
    if (path == "-" && ++stdin_uses > 1) throw BadValue("terrain", "-", "standard input can be read only once");
    auto set = std::make_shared<const terrain::TerrainSet>(terrain::read_terrain(path));
    const std::string label = grid_label(*set);
    for (const std::string& l : labels)
      if (l == label)
        throw BadValue("terrain", path,
                       "a second grid of kind " + label + " (give one per kind, one of its junction tiles, one of other levels)");
    terrains.push_back(std::move(set));
    labels.push_back(label);
  }
  const std::string label = labels.size() == 1 ? labels[0] : "mixed";
  TrainOptions train = o.train;
  ActorCriticSpec net = o.net;
  const bool gate = !o.gate_experts.empty() || !o.init_gate.empty();
  if (gate && !o.init_policy.empty())
    throw BadValue("init-policy", "a gate starts over its experts, or from --init-gate: give no --init-policy");
  if (!o.gate_experts.empty()) train.gate_experts = control::load_gate_experts(o.gate_experts);
  // The initial gate is read on a resume too: its experts (those --gate-expert names replaced) and history layout
  // are the run's.
  std::shared_ptr<const control::Gate> init_gate;
  if (!o.init_gate.empty()) {
    init_gate = control::read_gate(o.init_gate);
    train.gate_experts = control::replace_gate_experts(init_gate->experts, std::move(train.gate_experts));
    train.gate_frames = init_gate->layout.frames;
    train.gate_stride = init_gate->layout.stride;
  }
  if (!o.distill_experts.empty()) train.distill_experts = control::load_gate_experts(o.distill_experts, "distill-expert");
  if (!o.distill_gate.empty()) train.distill_gate = control::read_gate(o.distill_gate);
  // The initial policy is read on a resume too: a student's history and network come from it.
  std::shared_ptr<const control::Policy> init;
  if (!o.init_policy.empty()) init = control::read_policy(o.init_policy);
  if (init && init->student) {
    train.student = true;
    train.student_frames = init->history.frames;
    train.student_stride = init->history.stride;
    net.encoder_channels = init->student_spec.channels;
    net.encoder_kernel = init->student_spec.kernel;
    net.encoder_stride = init->student_spec.stride;
  }
  Trainer trainer(train, o.ppo, net, o.sim, o.task, model, urdf, terrains, labels, &comm);
  if (init_gate && o.resume.empty()) {
    if (init_gate->normalize_obs != o.train.normalize_obs)
      throw BadValue("init-gate", o.init_gate, "its observation normalisation differs from " + BadValue::ref("normalize-obs"));
    try {
      trainer.warm_start_gate(*init_gate);
    } catch (const BadValue& e) {
      throw BadValue("init-gate", o.init_gate, e.problem);
    }
  }
  if (init && o.resume.empty()) {
    const control::Policy& p = *init;
    if (p.setup.sim.wheel_action_scale != o.sim.wheel_action_scale || p.setup.sim.leg_action_scale != o.sim.leg_action_scale)
      throw BadValue("init-policy", o.init_policy,
                     "trained with action scales leg " + std::to_string(p.setup.sim.leg_action_scale) + ", wheel " +
                         std::to_string(p.setup.sim.wheel_action_scale) + "; give the same scales");
    if (p.normalize_obs != o.train.normalize_obs)
      throw BadValue("init-policy", o.init_policy,
                     "its observation normalisation differs from " + BadValue::ref("normalize-obs"));
    try {
      trainer.warm_start(p);
    } catch (const BadValue& e) {
      throw BadValue("init-policy", o.init_policy, e.problem);  // its problem names its settings
    } catch (const UsageError& e) {
      throw BadValue("init-policy", o.init_policy, e.what());
    }
  }

  long long log_offset = -1;
  if (!o.resume.empty()) {
    io::Reader r(o.resume, kCheckpointFormat, 1);
    trainer.load_checkpoint(r.header());
    if (r.header().has("log_bytes")) log_offset = r.header().integer("log_bytes");
    // A checkpoint the log was not checked against (it could be read only once) gives the checksum it records.
    if (!resumed_log_checksum && r.header().has("log_crc32"))
      resumed_log_checksum = static_cast<uint32_t>(r.header().integer("log_crc32"));
    if (lead) std::fprintf(stderr, "%s: resumed %s at iteration %d\n", program.c_str(), o.resume.c_str(), trainer.iteration());
  }
  io::StreamHeader header;
  header.format = kTrainLogFormat;
  header.version_minor = io::kTrainLogMinor;
  header.producer = producer;
  header.args = args;
  header.extra.put("terrain", label);
  if (labels.size() > 1) header.extra.put("terrains", labels);
  std::vector<std::string> terms;
  for (int k = 0; k < task::kTermCount; ++k) terms.push_back(task::term_name(k));
  header.extra.put("reward_terms", terms);
  // From here a signal stops the run, a log or policy waiting on a FIFO's reader included.
  catch_stop_signals();
  std::unique_ptr<io::Writer> log;
  if (!o.log.empty() && lead) {
    io::WriterOptions lo;
    lo.json = o.json;
    lo.direct = o.log != "-";
    lo.resume_at = log_offset;
    lo.resume_records = static_cast<uint64_t>(trainer.iteration());  // a resumed log holds a record an iteration
    // Its checksum goes into the checkpoints: from 0, or from the resumed log's (none known: the checkpoints
    // record none, and a resume from them checks the log's shape alone).
    if (log_offset < 0) lo.checksum = 0;
    else lo.checksum = resumed_log_checksum;
    log = std::make_unique<io::Writer>(o.log, lo);
    if (log_offset < 0) log->write_header(header);
  }

  auto policy_header = [&](const char* format) {
    io::StreamHeader h;
    h.format = format;
    h.producer = producer;
    h.args = args;
    return h;
  };
  // The log goes in place (replacing an old one) at each checkpoint, before the checkpoint that records its length.
  auto save_checkpoint = [&]() {
    io::Map state = o.checkpoint.empty() ? io::Map() : trainer.checkpoint_map();  // every rank takes part
    if (!lead) return;
    if (log) log->publish();
    if (o.checkpoint.empty()) return;
    state.put("log_bytes", log ? log->bytes_written() : 0LL);
    if (log && log->checksum()) state.put("log_crc32", static_cast<long long>(*log->checksum()));  // a resume checks it
    io::write_object_file(o.checkpoint, policy_header(kCheckpointFormat), state);
  };

  bool tty = ::isatty(STDERR_FILENO);
  int threads_used = omp_get_max_threads();
  if (lead && comm.size() > 1)
    std::fprintf(stderr, "%s: %d processes, %d robots each\n", program.c_str(), comm.size(), o.train.num_envs / comm.size());
  if (lead)
    std::fprintf(stderr, "%s: %d robots on %s, %d threads, %d samples per iteration\n", program.c_str(), o.train.num_envs,
                 label.c_str(), threads_used, o.train.num_envs * o.ppo.steps_per_env);
  double elapsed = 0;
  int start_iteration = trainer.iteration();
  // Every rank stops at the same iteration: a signal to any of them stops all.
  bool stop = false;
  while (trainer.iteration() < o.iterations && !(stop = comm.any(stop_signal() != 0))) {
    io::Map rec = trainer.run_iteration();
    if (log) log->write(rec);
    const auto& t = trainer.last_times();
    elapsed += t.total;
    int done = trainer.iteration() - start_iteration;
    double left = elapsed / done * (o.iterations - trainer.iteration());
    const double level = trainer.mean_level();
    if (lead)
      std::fprintf(stderr, "%sit %5d/%d  reward %8.3f  success %5.1f%%  level %5.2f  %7.0f samples/s  %5.0fs left%s",
                 tty ? "\r" : "", trainer.iteration(), o.iterations, trainer.window_mean_reward(), 100.0 * trainer.window_success_rate(),
                 level, static_cast<double>(o.train.num_envs * o.ppo.steps_per_env) / t.total, left,
                 tty ? "" : "\n");
    if (trainer.iteration() % o.checkpoint_every == 0) save_checkpoint();
  }
  if (tty && lead) std::fprintf(stderr, "\n");
  // The policy first: a run that cannot write it has not succeeded, and leaves an old log as it was. A signal while
  // it waits on a FIFO's reader stops the run there: the checkpoint is still written.
  io::Map policy = trainer.policy_map();  // every rank takes part
  std::string unwritten;
  if (lead) {
    try {
      io::write_object_file(o.output, policy_header(gate ? control::kGateFormat : kPolicyFormat), policy);
    } catch (const Stopped& e) {
      stop = true;
      unwritten = std::string(", ") + e.what();
    }
  }
  stop = comm.any(stop);  // every rank saves the checkpoint with the lead
  const int sig = stop ? (stop_signal() != 0 ? stop_signal() : SIGTERM) : 0;
  if (stop || trainer.iteration() % o.checkpoint_every != 0) save_checkpoint();
  if (log) log->commit();
  if (stop && lead)
    std::fprintf(stderr, "%s: stopped by signal %d at iteration %d%s%s\n", program.c_str(), sig, trainer.iteration(),
                 unwritten.c_str(), o.checkpoint.empty() ? "" : ", checkpoint written");
  return stop ? 128 + sig : 0;
}

}  // namespace wh::rl
