// The simulator's settings: the solver's names and the checks every World runs on its SimConfig.
#include "sim/config.hpp"

#include <cmath>

#include "core/error.hpp"

namespace wh::sim {

const char* solver_name(Solver s) {
  switch (s) {
    case Solver::Auto: return "auto";
    case Solver::QuickStep: return "quickstep";
    case Solver::WorldStep: return "worldstep";
  }
  return "?";
}

Solver parse_solver(const std::string& s) {
  if (s == "auto") return Solver::Auto;
  if (s == "quickstep") return Solver::QuickStep;
  if (s == "worldstep") return Solver::WorldStep;
  throw UsageError("solver '" + s + "': expected auto, quickstep or worldstep");
}

void SimConfig::validate() const {
  auto bad = [](const std::string& what) { throw UsageError("simulator setting " + what); };
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(dt > 0 && dt <= 0.1)) bad("dt must be in (0, 0.1] s");
  if (decimation < 1 || decimation > 1000) bad("decimation must be in 1..1000");
  if (!finite(gravity)) bad("gravity must be finite");
  if (quickstep_iterations < 1 || quickstep_iterations > 10000) bad("quickstep iterations must be in 1..10000");
  if (!(quickstep_sor > 0 && quickstep_sor < 2)) bad("quickstep SOR factor must be in (0, 2)");
  if (!(erp >= 0 && erp <= 1) || !(contact_erp >= 0 && contact_erp <= 1)) bad("ERP must be in [0, 1]");
  if (!(cfm >= 0 && finite(cfm)) || !(contact_cfm >= 0 && finite(contact_cfm))) bad("CFM must be >= 0");
  if (!(friction >= 0 && finite(friction))) bad("friction must be >= 0");
  if (!(held_read_tolerance >= 0 && held_read_tolerance < 0.1)) bad("held read tolerance must be in [0, 0.1)");
  if (!(wheel_roll_friction >= 0 && finite(wheel_roll_friction)) || !(wheel_side_friction >= 0 && finite(wheel_side_friction)))
    bad("wheel friction factors must be >= 0");
  if (!(contact_layer >= 0 && finite(contact_layer))) bad("contact layer must be >= 0");
  if (!(contact_max_correcting_vel > 0)) bad("contact max correcting velocity must be > 0");
  if (max_contacts_per_pair < 1 || max_contacts_per_pair > 8) bad("contacts per pair must be in 1..8");
  for (double g : {leg_kp, leg_kd, wheel_kp, wheel_kd})
    if (!(g >= 0 && finite(g))) bad("gains must be >= 0");
  if (!finite(leg_action_scale) || !finite(wheel_action_scale)) bad("action scales must be finite");
  if (!(action_clip > 0)) bad("action clip must be > 0");
  if (!(spawn_height >= 0 && finite(spawn_height))) bad("spawn height must be >= 0");
  if (!(max_linear_speed > 0) || !(max_angular_speed > 0)) bad("blow-up speed limits must be > 0");
}

}  // namespace wh::sim
