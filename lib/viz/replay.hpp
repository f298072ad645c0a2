// A 3-D replay of one episode, read: the terrain, the robot's collision shapes posed per frame by the model's
// forward kinematics (computed here, never in the page) and a goal marker, for the page (replay_page.hpp) to show.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "io/record.hpp"
#include "robot/model.hpp"
#include "terrain/terrain.hpp"

namespace wh::viz {

// Debian's three.js (libjs-three), the build the page inlines.
inline constexpr const char* kDefaultThreeJs = "/usr/share/javascript/three/three.min.js";

struct ReplayOptions {
  std::string input = "-";    // a wheely.rollout or wheely.trajectory stream
  std::string output = "-";   // the HTML page
  std::string robot;          // the robot's URDF; its <robot name> must be the stream's robot
  std::string terrain;        // a terrain stream; empty: the rollout header's description (or the trajectory's file)
  long long episode = -1;     // -1: the first episode in the stream
  std::string three_js = kDefaultThreeJs;
};

// One step record's pose: what forward kinematics needs.
struct StepPose {
  std::array<double, 3> base_pos{};
  std::array<double, 4> base_quat{1, 0, 0, 0};  // w x y z
  std::vector<double> joint_pos;                 // in the stream's joint_names order
};

// Maps the stream's joint order onto the model's joints; throws Error naming the stream for a joint the model
// lacks or a model joint the stream does not give.
class PoseSolver {
 public:
  PoseSolver(const robot::Model& model, const std::vector<std::string>& joint_names, const std::string& stream);
  // World link frame of every model body (Model::bodies order) for one step.
  std::vector<robot::Transform> link_poses(const StepPose& s) const;

 private:
  const robot::Model& model_;
  std::vector<int> stream_index_;  // per model joint: its place in the stream's joint arrays
};

// One frame of the page: the step's time, every body's world pose and the labels shown beside the view.
struct Frame {
  double t = 0;
  std::vector<robot::Transform> bodies;
  std::array<double, 3> base_pos{};  // the stream's own base position (what the page must draw)
  std::string terrain_kind;          // the kind under the base (or the terrain type for older streams)
  int level = 0;
  std::string expert, selected;      // moe-run only: the expert that acted and the selector's choice
  std::vector<float> gate_weights;   // moe-run --gate only: the gate's weight of each expert (expert: the heaviest)
};

// Everything one page shows.
struct Replay {
  std::string source;       // the input's name, for the title
  std::string format;       // wheely.rollout or wheely.trajectory
  std::string controller;   // the header's controller (rollout), else "wheely-sim"
  long long episode = 0;
  double control_dt = 0.02;
  robot::Model model;
  std::vector<terrain::Piece> ground;  // the pieces of the episode's world (none: the plane z = 0)
  std::optional<std::array<double, 3>> goal;
  double goal_radius = 0.1;
  bool mixture = false;     // the step records carry expert choices (moe-run)
  std::vector<std::string> gate_experts;  // a gate's experts, in its weights' order (moe-run --gate)
  std::vector<Frame> frames;
};

// Reads the stream, the robot and the terrain into a Replay; throws Error (exit 1) naming the file and what was
// expected for a stream without step records, another robot, or an episode that is not there.
Replay read_replay(const ReplayOptions& o);

// The terrain a rollout header describes (its `terrain` map), regenerated exactly as terrain-gen made it.
terrain::TerrainSet terrain_from_description(const io::Fields& description);

}  // namespace wh::viz
