// The same robot (robots/wheely.urdf, loaded by MuJoCo's own URDF importer) on the same terrain tile in MuJoCo
// 2.2.2, the same workload as ode_bench.cpp: robot-steps per second and where MuJoCo's time goes.
// Benchmark-only: needs libmujoco-dev; built by bench/sim/run.sh, never by the main build.
#include <mujoco/mujoco.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/wheely_sim.hpp"
#include "robot/model.hpp"
#include "robot/wheely.hpp"
#include "terrain/terrain.hpp"

using namespace wh;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

mjtNum ticks() {
  return static_cast<mjtNum>(
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"MuJoCo robot-steps per second on a terrain tile"};
  std::string robot = app::share_path("robots/wheely.urdf"), terrain = "plane", solver = "Newton", xml_out;
  int tile = 0, threads = 1, envs_per_thread = 8, iterations = 100;
  double seconds = 4.0, wheel = 10.0;
  bool profile = false;
  app.add_option("--robot", robot);
  app.add_option("--terrain", terrain, "wheely.terrain stream, or plane");
  app.add_option("--tile", tile);
  app.add_option("--threads", threads);
  app.add_option("--envs-per-thread", envs_per_thread);
  app.add_option("--seconds", seconds);
  app.add_option("--solver", solver, "Newton, CG or PGS");
  app.add_option("--iterations", iterations);
  app.add_option("--wheel-speed", wheel);
  app.add_option("--save-xml", xml_out, "write the MJCF world built for the run");
  app.add_flag("--profile", profile);
  CLI11_PARSE(app, argc, argv);

  // 1. MuJoCo imports the URDF itself (it welds the root to the world); we make the root free.
  char err[1000] = "";
  mjModel* imported = mj_loadXML(robot.c_str(), nullptr, err, sizeof err);
  if (!imported) {
    std::fprintf(stderr, "mujoco_bench: %s: %s\n", robot.c_str(), err);
    return 1;
  }
  const std::string tmp = "/tmp/wheely_mj_import_" + std::to_string(::getpid()) + ".xml";
  mj_saveLastXML(tmp.c_str(), imported, err, sizeof err);
  mj_deleteModel(imported);
  std::string text = slurp(tmp);
  std::remove(tmp.c_str());
  const size_t wb = text.find("<worldbody>") + std::string("<worldbody>").size();
  const size_t we = text.rfind("</worldbody>");
  std::string tree = text.substr(wb, we - wb);

  robot::Model model = robot::load_urdf(robot);
  robot::JointMap map = robot::joint_map(model);
  const robot::Body& base = model.bodies[0];
  sim::SimConfig cfg;  // the ODE defaults: gains, scales, dt, friction
  for (size_t k = 0; k < map.size(); ++k) {
    if (map.velocity_control[k]) continue;
    const std::string tag = "<joint name=\"" + map.names[k] + "\"";
    size_t p = tree.find(tag);
    if (p != std::string::npos) tree.insert(p + tag.size(), " damping=\"" + num(cfg.leg_kd) + "\"");
  }

  // 2. The terrain, as in lib/sim/ground.cpp: boxes, a heightfield, a floor 2 m below the lowest point.
  std::string assets, ground;
  terrain::TerrainSet set;
  const terrain::Piece* piece = nullptr;
  const terrain::Heightfield* hf = nullptr;
  double hf_lo = 0, hf_hi = 0;
  std::string label = "plane";
  if (terrain == "plane") {
    ground = "<geom type=\"plane\" size=\"0 0 1\"/>";
  } else {
    set = terrain::read_terrain(terrain);
    piece = &set.tile(tile);
    label = std::string(terrain::type_name(piece->type)) + "-" + terrain::direction_name(piece->direction) + ":" +
            std::to_string(piece->level);
    double lowest = 1e9;
    for (const terrain::Piece* p : set.world(tile)) {
      for (const terrain::Box& b : p->boxes) {
        ground += "<geom type=\"box\" pos=\"" + num(b.center[0]) + " " + num(b.center[1]) + " " + num(b.center[2]) +
                  "\" size=\"" + num(b.size[0] / 2) + " " + num(b.size[1] / 2) + " " + num(b.size[2] / 2) + "\"/>";
        lowest = std::min(lowest, b.center[2] + b.size[2] / 2);
      }
      if (p->heightfield) hf = &*p->heightfield;
    }
    if (hf) {
      hf_lo = hf->min_height();
      hf_hi = hf->max_height();
      lowest = std::min(lowest, hf_lo);
      const double rx = 0.5 * (hf->nx - 1) * hf->cell, ry = 0.5 * (hf->ny - 1) * hf->cell;
      assets += "<hfield name=\"terrain\" nrow=\"" + std::to_string(hf->ny) + "\" ncol=\"" + std::to_string(hf->nx) +
                "\" size=\"" + num(rx) + " " + num(ry) + " " + num(std::max(hf_hi - hf_lo, 1e-3)) + " 1\"/>";
      ground += "<geom type=\"hfield\" hfield=\"terrain\" pos=\"" + num(hf->x0 + rx) + " " + num(hf->y0 + ry) + " " +
                num(hf_lo) + "\"/>";
    }
    ground += "<geom type=\"plane\" size=\"0 0 1\" pos=\"0 0 " + num(lowest - cfg.floor_depth) + "\"/>";
  }

  // 3. The world: free base with the URDF's base inertial, actuators with the authors' gains and effort limits.
  const robot::Mat3& I = base.inertia;
  std::string act;
  for (size_t k = 0; k < map.size(); ++k) {
    const robot::Joint& j = model.joints[map.model_joint[k]];
    const std::string range = "forcelimited=\"true\" forcerange=\"" + num(-j.effort) + " " + num(j.effort) + "\"";
    if (map.velocity_control[k])
      act += "<velocity joint=\"" + j.name + "\" kv=\"" + num(cfg.wheel_kp) + "\" " + range + "/>";
    else
      act += "<position joint=\"" + j.name + "\" kp=\"" + num(cfg.leg_kp) + "\" " + range + "/>";
  }
  std::string mjcf =
      "<mujoco model=\"wheely_bench\"><compiler angle=\"radian\" autolimits=\"true\"/>"
      "<option timestep=\"" + num(cfg.dt) + "\" integrator=\"implicit\" solver=\"" + solver + "\" iterations=\"" +
      std::to_string(iterations) + "\" tolerance=\"1e-8\" cone=\"pyramidal\"/>"
      "<size njmax=\"2000\" nconmax=\"500\"/>"
      "<default><geom friction=\"" + num(cfg.friction) + " 0.005 0.0001\"/></default>"
      "<asset>" + assets + "</asset><worldbody>" + ground +
      "<body name=\"base\"><freejoint name=\"root\"/><inertial pos=\"" + num(base.com.x()) + " " + num(base.com.y()) +
      " " + num(base.com.z()) + "\" mass=\"" + num(base.mass) + "\" fullinertia=\"" + num(I(0, 0)) + " " + num(I(1, 1)) +
      " " + num(I(2, 2)) + " " + num(I(0, 1)) + " " + num(I(0, 2)) + " " + num(I(1, 2)) + "\"/>" + tree +
      "</body></worldbody><actuator>" + act + "</actuator></mujoco>";
  const std::string world_xml = xml_out.empty() ? "/tmp/wheely_mj_world_" + std::to_string(::getpid()) + ".xml" : xml_out;
  {
    std::ofstream f(world_xml);
    f << mjcf;
  }
  mjModel* m = mj_loadXML(world_xml.c_str(), nullptr, err, sizeof err);
  if (xml_out.empty()) std::remove(world_xml.c_str());
  if (!m) {
    std::fprintf(stderr, "mujoco_bench: world: %s\n", err);
    return 1;
  }
  if (hf) {
    // MuJoCo scales [0, 1] data by the elevation size; row r is at y = y0 + r cell.
    const int id = mj_name2id(m, mjOBJ_HFIELD, "terrain");
    const double span = std::max(hf_hi - hf_lo, 1e-3);
    for (int r = 0; r < hf->ny; ++r)
      for (int c = 0; c < hf->nx; ++c)
        m->hfield_data[m->hfield_adr[id] + r * hf->nx + c] =
            static_cast<float>((hf->heights[static_cast<size_t>(r) * hf->nx + c] - hf_lo) / span);
  }
  if (profile) mjcb_time = ticks;

  // 4. Robots spread along the spawn strip, in the default pose, rolling forward.
  const size_t n = static_cast<size_t>(threads * envs_per_thread);
  std::vector<mjData*> data(n);
  std::vector<double> signs = robot::forward_wheel_signs(model);
  for (size_t i = 0; i < n; ++i) {
    mjData* d = mj_makeData(m);
    double x = 0, y = static_cast<double>(i), z = 0, heading = 0;
    if (piece) {
      const double y0 = piece->spawn.min[1] + 0.3, y1 = piece->spawn.max[1] - 0.3;
      x = 0.5 * (piece->spawn.min[0] + piece->spawn.max[0]);
      y = y0 + (y1 - y0) * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
      z = piece->spawn.z;
      heading = piece->spawn.heading;
    }
    d->qpos[0] = x;
    d->qpos[1] = y;
    d->qpos[2] = z + cfg.spawn_height;
    d->qpos[3] = std::cos(heading / 2);
    d->qpos[6] = std::sin(heading / 2);
    for (size_t k = 0; k < map.size(); ++k) {
      const int jid = mj_name2id(m, mjOBJ_JOINT, map.names[k].c_str());
      d->qpos[m->jnt_qposadr[jid]] = map.default_pos[k];
      d->ctrl[k] = map.velocity_control[k] ? signs[k] * wheel : map.default_pos[k];
    }
    mj_forward(m, d);
    data[i] = d;
  }
  auto step_all = [&](int steps) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (long i = 0; i < static_cast<long>(n); ++i)
      for (int s = 0; s < steps; ++s) mj_step(m, data[i]);
  };
  const int warm = static_cast<int>(std::lround(1.0 / cfg.dt)), timed = static_cast<int>(std::lround(seconds / cfg.dt));
  step_all(warm);
  for (mjData* d : data)
    for (int t = 0; t < mjNTIMER; ++t) d->timer[t].duration = 0, d->timer[t].number = 0;
  const double c0 = static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
  const auto w0 = std::chrono::steady_clock::now();
  step_all(timed);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double cpu = static_cast<double>(std::clock()) / CLOCKS_PER_SEC - c0;
  const double steps = static_cast<double>(timed) * static_cast<double>(n);
  double mean_x = 0, ncon = 0, mean_z = 0;
  int bad = 0;
  for (mjData* d : data) {
    mean_x += d->qpos[0] / static_cast<double>(n);
    mean_z += d->qpos[2] / static_cast<double>(n);
    ncon += d->ncon / static_cast<double>(n);
    for (int w = 0; w < mjNWARNING; ++w) bad += d->warning[w].number;
  }
  std::printf("mujoco terrain=%s solver=%s threads=%d envs=%zu steps_per_s=%.0f per_thread_cpu_steps_per_s=%.0f "
              "warnings=%d mean_x=%.2f mean_z=%.3f contacts=%.1f",
              label.c_str(), solver.c_str(), threads, n, steps / wall, steps / cpu, bad, mean_x, mean_z, ncon);
  if (profile) {
    double total = 0, col = 0, con = 0;
    for (mjData* d : data) {
      total += d->timer[mjTIMER_STEP].duration;
      col += d->timer[mjTIMER_POS_COLLISION].duration;
      con += d->timer[mjTIMER_CONSTRAINT].duration;
    }
    std::printf(" collision=%.1f%% solver=%.1f%% other=%.1f%% us_per_step=%.1f", 100 * col / total, 100 * con / total,
                100 * (total - col - con) / total, total / steps);
  }
  std::printf("\n");
  for (mjData* d : data) mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
