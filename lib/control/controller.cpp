// The built-in controllers by name (make_builtin), and the check that two controllers' settings agree.
#include "control/controller.hpp"

#include "control/bezier_gait.hpp"
#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "task/observation.hpp"
#include "task/robot_file.hpp"
#include "task/settings.hpp"

namespace wh::control {

void check_same_drive(const Setup& a, const Setup& b, const std::string& who, const std::string& than) {
  if (const std::string d = task::layout_difference(task::observation_layout(a.task), task::observation_layout(b.task));
      !d.empty())
    throw Error(who + " was trained with other observations than " + than + ": " + d);
  // One URDF driven otherwise (another pose, other joints or fall bodies); a robot file that restates a bare
  // URDF's conventions (an expert made before robot files) drives it alike.
  if (!task::same_drive(*a.model, *b.model))
    throw Error(who + " was trained with another robot file than " + than + " (other joints, default pose or fall bodies)");
  if (task::to_map(a.sim).bytes() != task::to_map(b.sim).bytes())
    throw Error(who + " was trained with other simulator settings than " + than);
}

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
