// The built-in controllers by name (make_builtin).
#include "control/controller.hpp"

#include "control/bezier_gait.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "task/robot_file.hpp"

namespace wh::control {

std::unique_ptr<Controller> make_builtin(const std::string& name, std::shared_ptr<const robot::Model> model,
                                         const GaitConfig& gait) {
  if (name == "bezier") {
    Setup s;
    s.name = "bezier";
    task::apply_robot_settings(*model, s.sim, &s.task);  // the robot file's gains and scales
    s.model = std::move(model);
    return std::make_unique<BezierGait>(std::move(s), gait);
  }
  throw BadValue("controller", name, "expected bezier");
}

}  // namespace wh::control
