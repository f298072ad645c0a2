// Every simulator and task setting as a command-line flag (and so a TOML key), and as a map inside policy and
// checkpoint files, so a policy carries the exact settings it was trained with.
#pragma once
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "io/record.hpp"
#include "sim/config.hpp"
#include "task/config.hpp"

namespace wh::task {

// Flags named after the fields (--dt, --leg-kp, --reward-proximity, ...), grouped in --help.
void add_sim_options(CLI::App& app, sim::SimConfig& c);
void add_task_options(CLI::App& app, TaskConfig& c);
// Only the named simulation settings ("dt", "solver", ...), in that order: for a program that takes a few of them,
// still with the table's names, ranges, help and defaults. An unknown name is a programming error (logic_error).
void add_sim_options(CLI::App& app, sim::SimConfig& c, const std::vector<std::string>& names);

// A numeric simulation or task setting by its flag name without dashes ("leg-kp", "obs-scale-dof-vel"): its range,
// and setting it (robot files give these), which returns the value it had. False when there is no such setting.
bool setting_range(const std::string& name, double& lo, double& hi);
double set_setting(const std::string& name, double value, sim::SimConfig& sim, TaskConfig* task);

io::Map to_map(const sim::SimConfig& c);
io::Map to_map(const TaskConfig& c);
// Fields absent from the map keep their defaults (older files); present ones are type-checked.
sim::SimConfig sim_config_from_fields(const io::Fields& f);
TaskConfig task_config_from_fields(const io::Fields& f);

}  // namespace wh::task
