// The settings table (task/settings) as the programs' flags: --NAME for every field, its range checked as it is read.
#include "app/setting_flags.hpp"

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "task/robot_file.hpp"
#include "task/settings.hpp"

namespace wh::app {

namespace {

using task::Field;
using task::kRewardScaleMax;
using task::kTermCount;
using task::TaskConfig;
using task::term_name;
using S = sim::SimConfig;

std::string reward_flag(int t) {
  std::string n = std::string("reward-") + term_name(t);
  for (char& ch : n)
    if (ch == '_') ch = '-';
  return n;
}

// One field as the flag --NAME: its range checked as it is read, its help and default shown in --help.
template <typename C>
void add_option(CLI::App& app, C& c, const Field<C>& f, const char* group) {
  std::string flagname = std::string("--") + f.name;
  CLI::Option* o = nullptr;
  if (f.num) o = app.add_option(flagname, f.num(c), f.help)->check(finite_range(f.lo, f.hi));
  else if (f.integer) o = app.add_option(flagname, f.integer(c), f.help)->check(CLI::Range(f.lo, f.hi));
  else o = app.add_option(flagname, f.flag(c), std::string(f.help) + " (true/false)");
  o->group(group)->capture_default_str();
}

// The fields as flags in `group`, but those recorded only when set in kGivenOnlyGroup (so are their flags).
template <typename C>
void add_options(CLI::App& app, C& c, const std::vector<Field<C>>& fields, const char* group) {
  for (const auto& f : fields) add_option(app, c, f, f.when_set ? kGivenOnlyGroup : group);
}

// --solver: a name refused as it is read (a usage error naming the flag), so the callback cannot throw.
void add_solver_option(CLI::App& app, sim::SimConfig& c) {
  const CLI::Validator known(
      [](std::string& s) -> std::string {
        if (s == "auto" || s == "quickstep" || s == "worldstep") return "";
        return "expected auto, quickstep or worldstep, got '" + s + "'";
      },
      "auto|quickstep|worldstep");
  app.add_option_function<std::string>(
         "--solver", [&c](const std::string& s) { c.solver = sim::parse_solver(s); },
         "ODE solver: auto, quickstep or worldstep")
      ->check(known)
      ->group("Simulation")
      ->default_str(sim::solver_name(c.solver));
}

}  // namespace

void add_sim_options(CLI::App& app, sim::SimConfig& c) {
  add_options(app, c, task::sim_fields(), "Simulation");
  add_solver_option(app, c);
}

void add_sim_options(CLI::App& app, sim::SimConfig& c, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (name == "solver") {
      add_solver_option(app, c);
      continue;
    }
    const Field<S>* f = task::sim_field(name);
    if (!f) throw std::logic_error("add_sim_options: no simulation setting '" + name + "'");
    add_option(app, c, *f, "Simulation");
  }
}

void add_task_options(CLI::App& app, TaskConfig& c) {
  add_options(app, c, task::task_fields(), "Task");
  for (int t = 0; t < kTermCount; ++t)
    app.add_option("--" + reward_flag(t), c.scale[t], std::string("Reward scale of the ") + term_name(t) + " term")
        ->check(finite_range(-kRewardScaleMax, kRewardScaleMax))
        ->group("Rewards")
        ->capture_default_str();
}

void add_perturbation_options(CLI::App& app, TaskConfig& c) {
  for (const auto& f : task::task_fields())
    if (f.evaluated) add_option(app, c, f, kGivenOnlyGroup);
}

std::vector<std::string> given_perturbations(const CLI::App& app) {
  std::vector<std::string> names;
  for (const auto& f : task::task_fields())
    if (f.evaluated && app.count(std::string("--") + f.name) > 0) names.push_back(f.name);
  return names;
}

void apply_robot_settings(const std::string& robot_path, CLI::App& app, sim::SimConfig& sim, TaskConfig* task) {
  auto given = [&](const std::string& setting) {
    const CLI::Option* opt = app.get_option_no_throw("--" + setting);
    return opt && opt->count() > 0;
  };
  for (const auto& [setting, value] : task::apply_robot_settings(robot_path, sim, task, given))
    if (CLI::Option* opt = app.get_option_no_throw("--" + setting)) {
      // What headers record of an option not given is its default: the robot file's value, as CLI11 writes one.
      std::ostringstream s;
      s << value;
      opt->default_str(s.str());
    }
}

}  // namespace wh::app
