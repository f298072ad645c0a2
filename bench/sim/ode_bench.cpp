// Robot-steps per second of Wheely in ODE (lib/sim), on a terrain tile, with N threads: the same workload as
// mujoco_bench.cpp (every robot rolling forward at 10 rad/s from the spawn strip), plus where the time goes.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/wheely_sim.hpp"
#include "robot/model.hpp"
#include "sim/batch.hpp"
#include "sim/ode_lcp.hpp"
#include "sim/ode_linalg.hpp"
#include "sim/ode_runtime.hpp"
#include "terrain/terrain.hpp"

using namespace wh;

namespace {

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ODE robot-steps per second on a terrain tile"};
  std::string robot = app::share_path("robots/wheely.urdf"), terrain = "plane", solver = "auto";
  int tile = 0, threads = 1, envs_per_thread = 8, iterations = 20, max_contacts = 4;
  double seconds = 4.0, wheel = 10.0;
  bool profile = false, unbounded = true, self_collision = true, fast_contacts = true, shared_memory = true;
  std::string kernels = "ours", lcp = "ours";
  app.add_option("--robot", robot);
  app.add_option("--terrain", terrain, "wheely.terrain stream, or plane");
  app.add_option("--tile", tile);
  app.add_option("--threads", threads);
  app.add_option("--envs-per-thread", envs_per_thread);
  app.add_option("--seconds", seconds, "simulated seconds timed (after 1 s of landing)");
  app.add_option("--solver", solver);
  app.add_option("--iterations", iterations);
  app.add_option("--max-contacts", max_contacts, "contact points per geom pair");
  app.add_option("--wheel-speed", wheel);
  app.add_flag("--profile", profile, "time the phases of each step (adds a little overhead)");
  app.add_flag("!--bounded-motors", unbounded, "solve every motor row with its effort bound");
  app.add_flag("!--no-self-collision", self_collision);
  app.add_flag("!--general-collider", fast_contacts, "wheels on box faces through ODE's cylinder-box collider too");
  app.add_flag("!--own-memory", shared_memory, "each world steps in its own working memory (ODE's default), not its thread's");
  app.add_option("--ode-kernels", kernels, "LDLT kernels of dWorldStep: ours (AVX2, lib/sim/ode_linalg) or libode")
      ->check(CLI::IsMember({"ours", "libode"}));
  app.add_option("--ode-lcp", lcp, "LCP driver of dWorldStep: ours (sparse Schur complement, lib/sim/ode_lcp) or libode")
      ->check(CLI::IsMember({"ours", "libode"}));
  CLI11_PARSE(app, argc, argv);

  sim::ode::set_fast_kernels(kernels == "ours");
  sim::ode::set_fast_lcp(lcp == "ours");
  sim::ode::set_shared_memory(shared_memory);
  auto model = std::make_shared<const robot::Model>(robot::load_urdf(robot));
  sim::SimConfig cfg;
  cfg.solver = sim::parse_solver(solver);
  cfg.quickstep_iterations = iterations;
  cfg.max_contacts_per_pair = max_contacts;
  cfg.profile = profile;
  cfg.unbounded_motors = unbounded;
  cfg.self_collision = self_collision;
  cfg.wheel_face_contacts = fast_contacts;
  std::shared_ptr<const sim::Ground> ground;
  terrain::TerrainSet set;
  const terrain::Piece* piece = nullptr;
  std::string label = "plane";
  if (terrain == "plane") {
    ground = sim::Ground::plane(0);
  } else {
    set = terrain::read_terrain(terrain);
    piece = &set.tile(tile);
    ground = sim::Ground::from_pieces(set.world(tile), cfg.floor_depth);
    label = std::string(terrain::type_name(piece->type)) + "-" + terrain::direction_name(piece->direction) + ":" +
            std::to_string(piece->level);
  }
  const size_t n = static_cast<size_t>(threads * envs_per_thread);
  sim::Batch batch(model, cfg, {ground}, n, threads, 1);
  for (size_t i = 0; i < n; ++i) {
    sim::Spawn s;
    if (piece) {
      // Spread the robots along the strip's centre line, 0.3 m from its ends.
      const double y0 = piece->spawn.min[1] + 0.3, y1 = piece->spawn.max[1] - 0.3;
      s.ground = {0.5 * (piece->spawn.min[0] + piece->spawn.max[0]), y0 + (y1 - y0) * (static_cast<double>(i) + 0.5) / static_cast<double>(n), piece->spawn.z};
      s.heading = piece->spawn.heading;
    } else {
      s.ground = {0, static_cast<double>(i), 0};
    }
    batch.reset(i, s);
  }
  std::vector<double> signs = robot::forward_wheel_signs(*model);
  std::vector<double> actions(n * batch.action_size(), 0.0);
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < batch.action_size(); ++k) actions[i * batch.action_size() + k] = signs[k] * wheel / cfg.wheel_action_scale;
  batch.set_actions(actions.data());
  const int warm = static_cast<int>(1.0 / cfg.control_dt()), timed = static_cast<int>(seconds / cfg.control_dt());
  for (int i = 0; i < warm; ++i) batch.step();
  for (size_t i = 0; i < n; ++i) batch.env(i).clear_timing();
  const double c0 = cpu_seconds();
  const auto w0 = std::chrono::steady_clock::now();
  for (int i = 0; i < timed; ++i) batch.step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double cpu = cpu_seconds() - c0;
  const double steps = static_cast<double>(timed) * cfg.decimation * static_cast<double>(n);
  double x = 0;
  sim::World::Timing t;
  for (size_t i = 0; i < n; ++i) {
    x += batch.state(i).base_pos[0] / static_cast<double>(n);
    const auto& e = batch.env(i).timing();
    t.control += e.control;
    t.collision += e.collision;
    t.solver += e.solver;
    t.sensing += e.sensing;
    t.steps += e.steps;
    t.resteps += e.resteps;
  }
  std::printf("ode terrain=%s solver=%s threads=%d envs=%zu steps_per_s=%.0f per_thread_cpu_steps_per_s=%.0f "
              "blowups=%zu mean_x=%.4f kernels=%s lcp=%s collider=%s memory=%s",
              label.c_str(), sim::solver_name(batch.solver()), threads, n, steps / wall, steps / cpu, batch.blow_ups(), x, kernels.c_str(), lcp.c_str(), fast_contacts ? "wheel-face" : "ode", shared_memory ? "thread" : "world");
  if (profile) {
    const double total = t.control + t.collision + t.solver + t.sensing;
    std::printf(" control=%.1f%% collision=%.1f%% solver=%.1f%% readback=%.1f%% resolves_per_step=%.3f us_per_step=%.1f",
                100 * t.control / total, 100 * t.collision / total, 100 * t.solver / total, 100 * t.sensing / total,
                static_cast<double>(t.resteps) / static_cast<double>(t.steps), 1e6 * total / static_cast<double>(t.steps));
  }
  if (threads == 1 && lcp == "ours") {
    // Our driver's counters (per thread: one thread steps every world here).
    const sim::ode::LcpStats ls = sim::ode::lcp_stats();
    const double calls = static_cast<double>(std::max<uint64_t>(ls.calls, 1));
    std::printf(" lcp_unbounded_rows=%.1f lcp_bounded_rows=%.1f lcp_analyses=%llu lcp_resolves=%llu lcp_calls=%llu",
                static_cast<double>(ls.unbounded) / calls, static_cast<double>(ls.bounded) / calls,
                static_cast<unsigned long long>(ls.analyses), static_cast<unsigned long long>(ls.resolves),
                static_cast<unsigned long long>(ls.calls));
  }
  std::printf("\n");
  return 0;
}
