// wheely-sim's job: one robot held, driven, replayed or piped on one tile, written as a trajectory.
#include "app/wheely_sim.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include "core/error.hpp"
#include "core/rng.hpp"
#include "io/bad_value.hpp"
#include "io/stream.hpp"
#include "robot/model.hpp"
#include "robot/wheely.hpp"
#include "task/robot_file.hpp"
#include "sim/trajectory.hpp"
#include "sim/world.hpp"
#include "terrain/terrain.hpp"

namespace wh::app {

using sim::Ground;
using sim::Spawn;
using sim::State;
using sim::StepLabels;
using sim::World;
using sim::kTrajectoryFormat;
using sim::kTrajectoryMajor;
using sim::kTrajectoryMinor;
using sim::state_record;
using sim::trajectory_header;
using io::ActionInput;

namespace {

struct Terrain {
  std::shared_ptr<const Ground> ground;
  terrain::TerrainSet set;
  std::vector<const terrain::Piece*> pieces;
  const terrain::Piece* tile = nullptr;
};

std::array<double, 2> parse_xy(const std::string& s) {
  double x, y;
  char extra;
  if (std::sscanf(s.c_str(), "%lf,%lf%c", &x, &y, &extra) != 2 || !std::isfinite(x) || !std::isfinite(y))
    throw BadValue("spawn", s, "expected centre, random, or X,Y in metres");
  return {x, y};
}

// The spawn point on the tile's strip (or the plane) and the heading.
Spawn choose_spawn(const SimOptions& o, const Terrain& t, Rng& rng) {
  Spawn s;
  if (o.spawn == "centre" || o.spawn == "center") {
    s.ground = t.tile ? t.tile->spawn.centre() : std::array<double, 3>{0, 0, 0};
  } else if (o.spawn == "random") {
    if (t.tile) {
      s.ground = t.tile->spawn.sample(rng);
    } else {
      s.ground = {rng.uniform(-1, 1), rng.uniform(-1, 1), 0};  // legged_gym's spread about the origin
    }
  } else {
    auto xy = parse_xy(o.spawn);
    double z = 0;
    if (!t.tile && (std::abs(xy[0]) > kMaxPlaneSpawn || std::abs(xy[1]) > kMaxPlaneSpawn))
      throw BadValue("spawn", o.spawn, "expected X and Y within 1e6 m of the origin (1,000 km) on the plane");
    if (t.tile) {
      z = t.set.height_at(xy[0], xy[1]);
      if (!std::isfinite(z))
        throw BadValue("spawn", o.spawn, "outside the terrain (tile " + std::to_string(o.tile) + " spans x " +
                     std::to_string(t.tile->min[0]) + ".." + std::to_string(t.tile->max[0]) + ", y " +
                     std::to_string(t.tile->min[1]) + ".." + std::to_string(t.tile->max[1]) + ")");
    }
    s.ground = {xy[0], xy[1], z};
  }
  s.heading = std::isfinite(o.heading) ? o.heading : (t.tile ? t.tile->spawn.heading : 0.0);
  return s;
}

StepLabels labels_at(const Terrain& t, const State& s, int episode, int tile) {
  StepLabels l;
  l.episode = episode;
  l.tile = tile;
  if (!t.tile) {
    l.terrain = "flat";
    l.level = 0;
    return l;
  }
  const terrain::Piece& p = terrain::piece_under(t.pieces, s.base_pos[0], s.base_pos[1]);
  l.terrain = terrain::type_name(terrain::kind_at(p, s.base_pos[0]).type);
  l.level = terrain::level_at(p, s.base_pos[0]);
  return l;
}

}  // namespace

int run_sim(const SimOptions& o, const std::string& producer, const io::Map& args) {
  if (o.mode != "hold" && o.mode != "drive" && o.mode != "replay" && o.mode != "pipe")
    throw BadValue("mode", o.mode, "expected hold, drive, replay or pipe");
  if (!(o.duration <= kMaxDuration)) throw BadValue("duration", "expected a number of seconds, at most 86400 (a day)");
  if (!(o.added_mass >= 0 && o.added_mass <= kMaxAddedMass)) throw BadValue("added-mass", "expected [0, 100] kg");
  if (o.mode == "replay" && o.actions.empty())
    throw BadValue("mode", "replay", "needs " + BadValue::ref("actions") + " FILE");
  if (o.mode != "replay" && !o.actions.empty())
    throw BadValue("actions", "only " + BadValue::ref("mode") + " replay reads actions");
  if (!(std::fabs(o.wheel_speed) <= kMaxWheelSpeed)) throw BadValue("wheel-speed", "expected -1000 to 1000 rad/s");
  if (o.tile < 0) throw BadValue("tile", "expected 0 or more");
  if (o.mode == "pipe" && o.out.output != "-")
    throw BadValue("mode", "pipe", "writes its states to stdout, in lockstep: drop " + BadValue::ref("output") +
                                       " (use tee to keep a copy)");
  o.sim.validate();

  robot::LoadOptions load;
  load.package_paths = o.package_paths;
  auto model = std::make_shared<const robot::Model>(task::load_robot(o.robot, load));
  std::vector<double> drive(robot::joint_map(*model).size(), 0.0);
  if (o.mode == "drive") {
    std::vector<double> signs = forward_wheel_signs(*model);
    for (size_t k = 0; k < drive.size(); ++k) drive[k] = signs[k] * o.wheel_speed / o.sim.wheel_action_scale;
  }

  Terrain t;
  if (o.terrain.empty()) {
    t.ground = Ground::plane(0);
  } else {
    t.set = terrain::read_terrain(o.terrain);
    if (t.set.pieces.empty()) throw Error(o.terrain + ": the terrain stream has no pieces");
    const int count = t.set.tile_count();
    if (o.tile >= count)
      throw BadValue("tile", std::to_string(o.tile), o.terrain + " has " + std::to_string(count) +
                       (count == 1 ? " tile (0)" : " tiles (0.." + std::to_string(count - 1) + ")"));
    t.pieces = t.set.world(o.tile);
    t.tile = &t.set.start_piece(o.tile);
    t.ground = Ground::from_pieces(t.pieces, o.sim.floor_depth);
  }

  Rng rng(o.seed);
  World w(model, o.sim, t.ground, o.seed);
  if (o.added_mass != 0) w.set_added_base_mass(o.added_mass);
  Spawn spawn = choose_spawn(o, t, rng);
  w.reset(spawn);

  std::unique_ptr<ActionInput> input;
  if (o.mode == "replay") input = std::make_unique<ActionInput>(o.actions);
  if (o.mode == "pipe") input = std::make_unique<ActionInput>("-");

  io::StreamHeader h;
  h.format = kTrajectoryFormat;
  h.version_major = kTrajectoryMajor;
  h.version_minor = kTrajectoryMinor;
  h.producer = producer;
  h.args = args;
  h.extra = trajectory_header(w);
  h.extra.put("mode", o.mode);
  h.extra.put("terrain", o.terrain.empty() ? std::string("plane") : o.terrain);
  h.extra.put("tile", o.tile);
  h.extra.put("spawn", spawn.ground);
  h.extra.put("heading", spawn.heading);
  h.extra.put("seed", o.seed);
  if (t.tile) {
    h.extra.put("terrain_type", terrain::type_name(t.tile->type));
    h.extra.put("terrain_direction", terrain::direction_name(t.tile->direction));
    h.extra.put("level", t.tile->level);
    io::Map goal;
    goal.put("center", t.tile->goal.center).put("radius", t.tile->goal.radius);
    h.extra.put("goal", goal);
  }

  // Pipe mode is lockstep: every record is written at once, so a driver reading our output never waits.
  io::WriterOptions wo;
  wo.json = o.out.json;
  wo.direct = o.mode == "pipe";
  io::Writer sink(o.out.output, wo);
  sink.write_header(h);
  int episode = 0;
  sink.write(state_record(w, labels_at(t, w.state(), episode, o.tile), nullptr));

  const double duration = o.duration >= 0 ? o.duration : (input ? INFINITY : 10.0);
  const double steps_d = std::isfinite(duration) ? std::round(duration / o.sim.control_dt()) : INFINITY;
  std::vector<double> action(w.action_size(), 0.0);
  for (double n = 0; n < steps_d; n += 1) {
    if (o.mode == "drive") action = drive;
    if (input) {
      const io::Fields* r = input->next();
      // A trajectory carries records without actions (each episode's first state): skip them when replaying. An
      // action stream has none, so there a record without one is refused below, as pipe mode refuses it.
      while (r && o.mode == "replay" && input->format() == kTrajectoryFormat && !r->has("action")) r = input->next();
      if (!r) break;
      if (r->has("reset") && r->boolean("reset")) {
        ++episode;
        if (o.spawn == "random") spawn = choose_spawn(o, t, rng);
        w.reset(spawn);
        sink.write(state_record(w, labels_at(t, w.state(), episode, o.tile), nullptr));
        continue;
      }
      input->action(*r, w.action_size(), action.data());
    }
    w.set_action(action.data());
    w.step();
    if (w.blown_up()) {
      // The last good state, flagged; then a fresh episode from the same spawn.
      sink.write(state_record(w, labels_at(t, w.state(), episode, o.tile), action.data()));
      ++episode;
      if (o.spawn == "random") spawn = choose_spawn(o, t, rng);
      w.reset(spawn);
      sink.write(state_record(w, labels_at(t, w.state(), episode, o.tile), nullptr));
      continue;
    }
    sink.write(state_record(w, labels_at(t, w.state(), episode, o.tile), action.data()));
  }
  sink.commit();
  return 0;
}

}  // namespace wh::app
