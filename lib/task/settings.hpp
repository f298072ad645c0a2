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

// The task settings an evaluation may perturb (observation noise, pushes, the hardware's errors: the table marks
// them) as flags into `c`, grouped "Perturbations", for rollout and moe-run.
void add_perturbation_options(CLI::App& app, TaskConfig& c);
// The names of those given, on the command line or in a --config file, in the table's order.
std::vector<std::string> given_perturbations(const CLI::App& app);
// The named task settings (the table's names; logic_error for another) copied from `from` into `to`.
void copy_task_settings(const TaskConfig& from, TaskConfig& to, const std::vector<std::string>& names);

io::Map to_map(const sim::SimConfig& c);
io::Map to_map(const TaskConfig& c);
// Fields absent from the map keep their defaults (older files); present ones are type-checked. The perturbations
// added later (the hardware's errors) are written only when set.
sim::SimConfig sim_config_from_fields(const io::Fields& f);
TaskConfig task_config_from_fields(const io::Fields& f);

}  // namespace wh::task
