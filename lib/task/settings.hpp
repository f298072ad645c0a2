// The simulator and task settings table: every setting's name, range and help, once, and the maps policy and
// checkpoint files carry them in, so a policy carries the exact settings it was trained with (app/setting_flags
// makes the same table the programs' flags and TOML keys).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "io/record.hpp"
#include "sim/config.hpp"
#include "task/config.hpp"

namespace wh::task {

// One setting of a config type: its name (the flag, the TOML key and the file's key), the range every value must
// lie in (flags and files alike), its help, and its accessor (one of the three, by the setting's type).
template <typename C>
struct Field {
  const char* name;
  double lo, hi;
  const char* help;
  std::function<double&(C&)> num;  // numeric fields
  std::function<bool&(C&)> flag;   // boolean fields
  std::function<int&(C&)> integer; // integer fields
  bool evaluated = false;  // the evaluation programs take it too (a perturbation: app::add_perturbation_options)
  bool when_set = false;   // in maps only when it is not its default, so files written without it keep their bytes
};

// The tables, in the order files and --help list them; the solver and the reward scales are apart (below).
const std::vector<Field<sim::SimConfig>>& sim_fields();
const std::vector<Field<TaskConfig>>& task_fields();
// The simulation or task setting named `name`, or nullptr.
const Field<sim::SimConfig>* sim_field(const std::string& name);
const Field<TaskConfig>* task_field(const std::string& name);
// Reward scales: any sign, but a finite size the returns can still be added up in.
inline constexpr double kRewardScaleMax = 1e4;

// The named task settings (the table's names; logic_error for another) copied from `from` into `to`.
void copy_task_settings(const TaskConfig& from, TaskConfig& to, const std::vector<std::string>& names);

// A numeric simulation or task setting by its flag name without dashes ("leg-kp", "obs-scale-dof-vel"): its range,
// and setting it (robot files give these), which returns the value it had. False when there is no such setting.
bool setting_range(const std::string& name, double& lo, double& hi);
double set_setting(const std::string& name, double value, sim::SimConfig& sim, TaskConfig* task);

// The control periods the settings allow, s: the physics step's range times the decimation's. A stream's or a
// file's control_dt outside it was made by no run of these programs (1e308 s gave a selector an infinite window).
void control_period_range(double& lo, double& hi);
// "" when dt lies in that range, else what was expected ("a control period of 1e-05 to 50 s (...), got 1e+308").
std::string control_period_problem(double dt);

io::Map to_map(const sim::SimConfig& c);
io::Map to_map(const TaskConfig& c);
// Fields absent from the map keep their defaults (older files); present ones are type-checked. The perturbations
// added later (the hardware's errors) are written only when set.
sim::SimConfig sim_config_from_fields(const io::Fields& f);
TaskConfig task_config_from_fields(const io::Fields& f);

}  // namespace wh::task
