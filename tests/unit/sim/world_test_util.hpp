// Shared helpers for the World's tests (tests/unit/sim/world*_test.cpp): the robots, a heightfield ramp, placing a
// body, and Wheely landed on a plane.
#pragma once
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "robot/model.hpp"
#include "sim/ode_pose.hpp"
#include "sim/world.hpp"

namespace world_test {

using namespace wh;
using namespace wh::sim;

inline const std::string kData = WHEELY_TEST_DATA;
inline const std::string kOurs = std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf";
inline const std::string kAuthors = std::string(WHEELY_SOURCE_DIR) + "/../shared/reference/wheely-authors/URDFs/V2-9.urdf";

inline std::shared_ptr<const robot::Model> load(const std::string& path) {
  return std::make_shared<const robot::Model>(robot::load_urdf(path));
}

inline std::shared_ptr<const robot::Model> wheely() {
  static std::shared_ptr<const robot::Model> m = load(kOurs);
  return m;
}

// A ramp rising along +x at angle theta through the origin, as a heightfield.
inline terrain::Heightfield ramp(double tan_theta) {
  terrain::Heightfield h;
  h.x0 = -2;
  h.y0 = -1;
  h.cell = 0.1;
  h.nx = 41;
  h.ny = 21;
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i) h.heights.push_back(static_cast<float>((h.x0 + i * h.cell) * tan_theta));
  return h;
}

// Place a free body's link frame at p with rotation R, at rest.
inline void place(World& w, size_t body, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  robot::Transform link = robot::Transform::Identity();
  link.linear() = R;
  link.translation() = p;
  set_body_pose(w.body(body), link, w.model().bodies[body].com);
}

// Land Wheely on a flat plane and let it settle for `settle` seconds of default-pose control.
inline std::unique_ptr<World> landed(const SimConfig& cfg, double settle = 1.0) {
  auto w = std::make_unique<World>(wheely(), cfg, Ground::plane(0), 7);
  std::vector<double> a(w->action_size(), 0.0);
  w->set_action(a.data());
  const int n = static_cast<int>(std::lround(settle / cfg.control_dt()));
  for (int i = 0; i < n; ++i) w->step();
  return w;
}

inline std::vector<double> drive_action(const SimConfig& cfg, double wheel_speed) {
  std::vector<double> a(16, 0.0);
  for (int k = 12; k < 16; ++k) a[k] = wheel_speed / cfg.wheel_action_scale;
  return a;
}


}  // namespace world_test
