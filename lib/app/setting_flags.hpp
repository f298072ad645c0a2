// Every simulator and task setting of the settings table (task/settings) as a command-line flag, and so a TOML key:
// --dt, --leg-kp, --reward-proximity, ..., grouped in --help, each range checked as the flag is read.
#pragma once
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sim/config.hpp"
#include "task/config.hpp"

namespace wh::app {

// Flags named after the fields, grouped in --help.
void add_sim_options(CLI::App& app, sim::SimConfig& c);
void add_task_options(CLI::App& app, task::TaskConfig& c);
// Only the named simulation settings ("dt", "solver", ...), in that order: for a program that takes a few of them,
// still with the table's names, ranges, help and defaults. An unknown name is a programming error (logic_error).
void add_sim_options(CLI::App& app, sim::SimConfig& c, const std::vector<std::string>& names);

// The task settings an evaluation may perturb (observation noise, pushes, the hardware's errors: the table marks
// them) as flags into `c`, grouped kGivenOnlyGroup ("Perturbations"), for rollout and moe-run.
void add_perturbation_options(CLI::App& app, task::TaskConfig& c);
// The names of those given, on the command line or in a --config file, in the table's order.
std::vector<std::string> given_perturbations(const CLI::App& app);

// The robot file --robot names (nothing for a bare URDF): its settings where the command line and --config give
// none, each then the flag's default, so a header's args record the value the run used.
void apply_robot_settings(const std::string& robot_path, CLI::App& app, sim::SimConfig& sim, task::TaskConfig* task);

}  // namespace wh::app
