// The same robot on the same terrain tile in MuJoCo 2.2.2 as ode_bench.cpp runs in ODE: robot-steps per second and
// where MuJoCo's time goes. The model, PD and stepping are the MuJoCo engine's (lib/sim/mujoco_world), as
// rollout --engine mujoco runs them. Built with the MuJoCo engine only (WHEELY_MUJOCO).
#include <mujoco/mujoco.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "robot/model.hpp"
#include "robot/wheely.hpp"
#include "sim/mujoco_world.hpp"
#include "terrain/terrain.hpp"

using namespace wh;

namespace {

// MuJoCo's timer callback: microseconds on the steady clock.
mjtNum ticks() {
  return static_cast<mjtNum>(
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"MuJoCo robot-steps per second on a terrain tile"};
  std::string robot = app::share_path("robots/wheely.urdf"), terrain = "plane", settings, xml_out;
  int tile = 0, threads = 1, envs_per_thread = 8;
  double seconds = 4.0, wheel = 10.0;
  bool profile = false;
  app.add_option("--robot", robot);
  app.add_option("--terrain", terrain, "wheely.terrain stream, or plane");
  app.add_option("--tile", tile);
  app.add_option("--threads", threads);
  app.add_option("--envs-per-thread", envs_per_thread);
  app.add_option("--seconds", seconds);
  app.add_option("--mujoco", settings, "MuJoCo settings, KEY=VALUE,... as rollout --mujoco takes them");
  app.add_option("--wheel-speed", wheel);
  app.add_option("--save-xml", xml_out, "write the MJCF world built for the run");
  app.add_flag("--profile", profile);
  CLI11_PARSE(app, argc, argv);

  auto model = std::make_shared<const robot::Model>(robot::load_urdf(robot));
  sim::SimConfig cfg;  // the ODE defaults: gains, dt, friction
  const sim::MujocoSettings ms = sim::parse_mujoco_settings(settings);
  terrain::TerrainSet set;
  const terrain::Piece* piece = nullptr;
  std::shared_ptr<const sim::Ground> ground = sim::Ground::plane(0);
  std::string label = "plane";
  if (terrain != "plane") {
    set = terrain::read_terrain(terrain);
    piece = &set.tile(tile);
    label = std::string(terrain::type_name(piece->type)) + "-" + terrain::direction_name(piece->direction) + ":" +
            std::to_string(piece->level);
    ground = sim::Ground::from_pieces(set.world(tile), cfg.floor_depth);
  }
  if (!xml_out.empty()) std::ofstream(xml_out) << sim::mujoco_xml(*model, *ground, cfg, ms);
  if (profile) mjcb_time = ticks;

  // Robots spread along the spawn strip, in the default pose, rolling forward.
  const size_t n = static_cast<size_t>(threads * envs_per_thread);
  std::vector<std::unique_ptr<sim::MujocoWorld>> worlds;
  const std::vector<double> signs = robot::forward_wheel_signs(*model);
  for (size_t i = 0; i < n; ++i) {
    auto w = std::make_unique<sim::MujocoWorld>(model, cfg, ground, ms);
    sim::Spawn sp;
    sp.ground = {0, static_cast<double>(i), 0};
    if (piece) {
      const double y0 = piece->spawn.min[1] + 0.3, y1 = piece->spawn.max[1] - 0.3;
      sp.ground = {0.5 * (piece->spawn.min[0] + piece->spawn.max[0]),
                   y0 + (y1 - y0) * (static_cast<double>(i) + 0.5) / static_cast<double>(n), piece->spawn.z};
      sp.heading = piece->spawn.heading;
    }
    w->reset(sp);
    std::vector<double> targets(w->joint_map().default_pos);
    for (size_t k = 0; k < targets.size(); ++k)
      if (w->joint_map().velocity_control[k]) targets[k] = signs[k] * wheel;
    w->set_targets(targets.data());
    worlds.push_back(std::move(w));
  }
  auto step_all = [&](int control_steps) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long i = 0; i < static_cast<long>(n); ++i)
      for (int s = 0; s < control_steps; ++s) worlds[static_cast<size_t>(i)]->step();
  };
  const double control_dt = cfg.control_dt();
  step_all(static_cast<int>(std::lround(1.0 / control_dt)));
  for (auto& w : worlds)
    for (int t = 0; t < mjNTIMER; ++t) w->mj_data()->timer[t].duration = 0, w->mj_data()->timer[t].number = 0;
  const int timed = static_cast<int>(std::lround(seconds / control_dt));
  long long resteps0 = 0;
  for (auto& w : worlds) resteps0 += w->resteps();
  const double c0 = static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
  const auto w0 = std::chrono::steady_clock::now();
  step_all(timed);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double cpu = static_cast<double>(std::clock()) / CLOCKS_PER_SEC - c0;
  const double steps = static_cast<double>(timed) * cfg.decimation * static_cast<double>(n);
  double mean_x = 0, ncon = 0, mean_z = 0, resteps = -static_cast<double>(resteps0);
  int bad = 0;
  for (auto& w : worlds) {
    mean_x += w->state().base_pos[0] / static_cast<double>(n);
    mean_z += w->state().base_pos[2] / static_cast<double>(n);
    ncon += w->mj_data()->ncon / static_cast<double>(n);
    resteps += static_cast<double>(w->resteps());
    bad += w->blown_up();
  }
  std::printf("mujoco terrain=%s threads=%d envs=%zu steps_per_s=%.0f per_thread_cpu_steps_per_s=%.0f "
              "blowups=%d mean_x=%.2f mean_z=%.3f contacts=%.1f resteps=%.1f%%",
              label.c_str(), threads, n, steps / wall, steps / cpu, bad, mean_x, mean_z, ncon, 100 * resteps / steps);
  if (profile) {
    double total = 0, col = 0, con = 0;
    for (auto& w : worlds) {
      total += w->mj_data()->timer[mjTIMER_STEP].duration;
      col += w->mj_data()->timer[mjTIMER_POS_COLLISION].duration;
      con += w->mj_data()->timer[mjTIMER_CONSTRAINT].duration;
    }
    std::printf(" collision=%.1f%% solver=%.1f%% other=%.1f%% us_per_step=%.1f", 100 * col / total, 100 * con / total,
                100 * (total - col - con) / total, total / steps);
  }
  std::printf("\n");
  return 0;
}
