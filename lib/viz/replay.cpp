// Reading a replay: the episode's steps from a rollout or trajectory stream, its robot posed per frame by forward
// kinematics, and its terrain (the stream's own, or regenerated from the rollout header's description).
#include "viz/replay.hpp"

#include <cmath>

#include "core/error.hpp"
#include "io/stream.hpp"
#include "task/robot_file.hpp"

namespace wh::viz {

namespace {

constexpr const char* kRollout = "wheely.rollout";
constexpr const char* kTrajectory = "wheely.trajectory";

// A header field that must be a list of strings.
std::vector<std::string> string_list(const io::Fields& f, const char* key) {
  const msgpack::object& o = f.get(key);
  if (o.type != msgpack::type::ARRAY) f.fail(key, "a list of strings");
  std::vector<std::string> out;
  for (uint32_t i = 0; i < o.via.array.size; ++i) {
    const msgpack::object& e = o.via.array.ptr[i];
    if (e.type != msgpack::type::STR) f.fail(key, "a list of strings");
    out.emplace_back(e.via.str.ptr, e.via.str.size);
  }
  return out;
}

// A field's numbers, each finite, exactly n of them.
std::vector<double> finite_numbers(const io::Fields& f, const char* key, size_t n) {
  std::vector<double> v = f.numbers(key, n);
  for (double x : v)
    if (!std::isfinite(x)) f.fail(key, std::to_string(n) + " finite numbers");
  return v;
}

// Re-throws a generator's usage complaint as bad input in the stream that described the terrain.
template <typename F>
terrain::TerrainSet regenerate(const io::Fields& d, F&& make) {
  try {
    return make();
  } catch (const UsageError& e) {
    throw Error(d.context() + ": header 'terrain' does not describe a terrain terrain-gen makes: " + e.what());
  }
}

}  // namespace

PoseSolver::PoseSolver(const robot::Model& model, const std::vector<std::string>& joint_names, const std::string& stream)
    : model_(model), stream_index_(model.joints.size(), -1) {
  for (size_t i = 0; i < joint_names.size(); ++i) {
    const int j = model.joint_index(joint_names[i]);
    if (j < 0)
      throw Error(stream + ": header 'joint_names': joint '" + joint_names[i] + "' is not a moving joint of robot '" +
                  model.name + "' (" + model.path + ")");
    stream_index_[static_cast<size_t>(j)] = static_cast<int>(i);
  }
  for (size_t j = 0; j < model.joints.size(); ++j)
    if (stream_index_[j] < 0)
      throw Error(stream + ": header 'joint_names': expected every moving joint of robot '" + model.name +
                  "', but '" + model.joints[j].name + "' is missing");
}

std::vector<robot::Transform> PoseSolver::link_poses(const StepPose& s) const {
  std::vector<double> q(model_.joints.size());
  for (size_t j = 0; j < q.size(); ++j) q[j] = s.joint_pos.at(static_cast<size_t>(stream_index_[j]));
  std::vector<robot::Transform> links = model_.forward_kinematics(q);
  robot::Transform base = robot::Transform::Identity();
  if (!model_.fixed_base()) {
    base.translation() = robot::Vec3(s.base_pos[0], s.base_pos[1], s.base_pos[2]);
    base.linear() = Eigen::Quaterniond(s.base_quat[0], s.base_quat[1], s.base_quat[2], s.base_quat[3])
                        .normalized()
                        .toRotationMatrix();
  }
  for (robot::Transform& t : links) t = base * t;
  return links;
}

terrain::TerrainSet terrain_from_description(const io::Fields& d) {
  terrain::LevelTable levels;
  levels.source = d.context() + ": header 'terrain' levels";
  for (const io::Fields& row : d.maps("levels")) {
    terrain::Level l;
    l.level = static_cast<int>(row.integer("level"));
    l.step_height = row.number("stair_step_height_m");
    l.smooth_slope_deg = row.number("smooth_slope_deg");
    l.rough_slope_deg = row.number("rough_slope_deg");
    levels.levels.push_back(l);
  }
  // The settings grids and courses share, under the same names in the description and in both specs.
  auto read_shared = [&](auto& spec) {
    spec.strip_length = d.number("strip_length");
    spec.step_length = d.number("step_length");
    spec.resolution = d.number("resolution");
    spec.rough_amplitude = d.number("rough_amplitude");
    spec.rough_cell = d.number("rough_cell");
    spec.seed = static_cast<uint64_t>(d.integer("seed"));
  };
  const std::string mode = d.string("mode");
  if (mode == "course") {
    return regenerate(d, [&] {
      terrain::CourseSpec spec = terrain::parse_course(d.string("course"));
      spec.width = d.number("course_width");
      read_shared(spec);
      return terrain::generate_course(spec, levels);
    });
  }
  if (mode == "courses") {
    return regenerate(d, [&] {
      terrain::CourseGridSpec spec;
      spec.rows = static_cast<int>(d.integer("rows"));
      spec.cols = static_cast<int>(d.integer("cols"));
      spec.first_level = static_cast<int>(d.integer("first_level"));
      spec.segments = static_cast<int>(d.integer("segments"));
      const std::vector<double> len = d.numbers("segment_length", 2);
      spec.min_length = len[0];
      spec.max_length = len[1];
      spec.kinds = terrain::parse_kinds(d.string("kinds"));
      spec.width = d.number("course_width");
      read_shared(spec);
      return terrain::generate_course_grid(spec, levels);
    });
  }
  if (mode != "grid") d.fail("mode", "'grid', 'course' or 'courses'");
  return regenerate(d, [&] {
    terrain::GridSpec spec;
    spec.type = terrain::parse_type(d.string("type"));
    spec.direction = terrain::parse_direction(d.string("direction"));
    spec.rows = static_cast<int>(d.integer("rows"));
    spec.cols = static_cast<int>(d.integer("cols"));
    spec.first_level = static_cast<int>(d.integer("first_level"));
    spec.tile_size = d.number("tile_size");
    read_shared(spec);
    return terrain::generate_grid(spec, levels);
  });
}

Replay read_replay(const ReplayOptions& o) {
  io::Reader in(o.input, "", 1);
  Replay r;
  r.source = in.name();
  r.format = in.format();
  if (r.format != kRollout && r.format != kTrajectory)
    throw Error(in.name() + ": format '" + r.format + "': expected wheely.rollout or wheely.trajectory");
  const bool rollout = r.format == kRollout;
  const io::Fields& h = in.header();
  r.controller = rollout && h.has("controller") ? h.string("controller") : "wheely-sim";
  if (rollout && h.has("controller_settings")) {
    const io::Fields settings = h.map("controller_settings");
    if (settings.has("kind") && settings.string("kind") == "gate") r.gate_experts = settings.strings("experts");
  }
  if (h.has("control_dt")) r.control_dt = h.number("control_dt");

  r.model = task::load_robot(o.robot);
  const char* name_key = rollout ? "robot" : "robot_name";
  if (h.has(name_key) && h.string(name_key) != r.model.name)
    throw Error(in.name() + ": header '" + name_key + "': robot '" + h.string(name_key) + "' is not " + o.robot +
                "'s ('" + r.model.name + "'): give its robot file or URDF with --robot");
  const PoseSolver solver(r.model, string_list(h, "joint_names"), in.name());
  const size_t joints = r.model.joints.size();

  // The episode's step records in order, and its summary record (rollout) for the tile and the goal.
  long long episode = o.episode;
  int tile = rollout ? 0 : (h.has("tile") ? static_cast<int>(h.integer("tile")) : 0);
  bool tile_known = !rollout;
  while (const io::Fields* f = in.next()) {
    std::string kind = "step";
    if (rollout) {
      kind = f->string("kind");
      if (kind != "step" && kind != "episode") continue;
    }
    const long long e = f->integer("episode");
    if (episode < 0) episode = e;
    if (e != episode) {
      if (!r.frames.empty()) break;  // streams come in episode order: this episode is over
      continue;
    }
    if (kind == "episode") {
      tile = static_cast<int>(f->integer("tile"));
      tile_known = true;
      if (f->has("goal")) r.goal = f->vec3("goal");
      break;  // a rollout's summary follows its steps
    }
    StepPose p;
    const std::vector<double> pos = finite_numbers(*f, "base_pos", 3);
    const std::vector<double> quat = finite_numbers(*f, "base_quat", 4);
    for (int k = 0; k < 3; ++k) p.base_pos[k] = pos[k];
    for (int k = 0; k < 4; ++k) p.base_quat[k] = quat[k];
    if (std::abs(Eigen::Vector4d(quat[0], quat[1], quat[2], quat[3]).norm() - 1) > 1e-3)
      f->fail("base_quat", "a unit quaternion [w, x, y, z]");
    p.joint_pos = finite_numbers(*f, "joint_pos", joints);
    Frame fr;
    fr.t = f->number("t");
    fr.base_pos = p.base_pos;
    fr.bodies = solver.link_poses(p);
    if (f->has("terrain_kind")) fr.terrain_kind = f->string("terrain_kind");
    else if (f->has("terrain")) fr.terrain_kind = f->string("terrain");
    if (f->has("level")) fr.level = static_cast<int>(f->integer("level"));
    if (f->has("expert")) {
      fr.expert = f->string("expert");
      r.mixture = true;
    }
    if (f->has("selected")) fr.selected = f->string("selected");
    if (!r.gate_experts.empty() && f->has("gate_weights")) {
      fr.gate_weights = f->floats("gate_weights", r.gate_experts.size());
      fr.expert = f->string("gate_top");
      r.mixture = true;
    }
    if (!tile_known && f->has("tile")) tile = static_cast<int>(f->integer("tile"));
    r.frames.push_back(std::move(fr));
  }
  if (r.frames.empty()) {
    if (o.episode >= 0)
      throw Error(in.name() + ": no step records of episode " + std::to_string(o.episode) +
                  ": expected an episode the stream holds (see its episode numbers)");
    throw Error(in.name() + ": no step records: expected a stream with them (rollout or moe-run without "
                "--summary-only, or wheely-sim)");
  }
  r.episode = episode;

  // The ground: the terrain stream given, else what the header describes (rollout) or names (wheely-sim).
  std::optional<terrain::TerrainSet> set;
  if (!o.terrain.empty()) set = terrain::read_terrain(o.terrain);
  else if (rollout && h.has("terrain")) set = terrain_from_description(h.map("terrain"));
  else if (!rollout && h.has("terrain") && h.string("terrain") != "plane") set = terrain::read_terrain(h.string("terrain"));
  if (set) {
    if (set->mode != "course" && (tile < 0 || tile >= set->tile_count()))
      throw Error(in.name() + ": tile " + std::to_string(tile) + " is not in the terrain (" +
                  std::to_string(set->tile_count()) + " tiles): give the stream's own terrain with -t");
    for (const terrain::Piece* p : set->world(tile)) r.ground.push_back(*p);
  }
  if (!rollout && h.has("goal")) {
    const io::Fields g = h.map("goal");
    r.goal = g.vec3("center");
    r.goal_radius = g.number("radius");
  } else if (!r.ground.empty()) {
    if (!r.goal) r.goal = r.ground.front().goal.center;
    r.goal_radius = r.ground.front().goal.radius;
  }
  return r;
}

}  // namespace wh::viz
