// A controller outside the simulator: the simulator's state records (its raw sensors with the base pose, or with
// the two commands) give exactly the task's own observations and the actions the controller takes in process;
// an episode-start marker resets it and nothing else does; bad records and disagreeing headers are errors that
// name the field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "app/cli.hpp"
#include "control/policy.hpp"
#include "eval/controller_io.hpp"
#include "eval/rollout.hpp"
#include "sim/ground.hpp"
#include "sim/trajectory.hpp"
#include "task/goal_env.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::eval;

namespace {

std::shared_ptr<const control::Policy> student() {
  static auto p = control::read_policy(app::share_path("policies/student.policy"));
  return p;
}

// A header as wheely-sim writes it for a world, with the goal at `goal`.
io::Map sim_header(const sim::World& w, const std::array<double, 3>& goal) {
  io::Map h = sim::trajectory_header(w);
  io::Map g;
  g.put("center", goal).put("radius", 0.1);
  h.put("goal", g);
  return h;
}

// The student's own episode on a flat 3 m tile, as rollout runs it.
struct Episode {
  terrain::TerrainSet set;
  std::unique_ptr<task::GoalEnv> env;
  const terrain::Piece* piece = nullptr;

  Episode() {
    terrain::GridSpec g;
    g.rows = 1;
    g.cols = 1;
    g.tile_size = 3;
    set = terrain::generate_grid(g, terrain::read_levels(app::share_path("terrains/levels.csv")));
    const control::PolicyController c(student());
    const task::TaskConfig task = rollout_task_config(c, RolloutOptions{});
    env = std::make_unique<task::GoalEnv>(student()->setup.model, student()->setup.sim, task, 7);
    piece = &set.start_piece(0);
    env->reset(*piece, sim::Ground::from_pieces(set.world(0), student()->setup.sim.floor_depth), 1);
  }
};

// Answers a record built as a Map.
bool answer(LockstepController& c, const io::Map& record, double* action) {
  const msgpack::object_handle h = test::unpack(record);
  return c.answer(io::Fields(h.get(), "in"), action);
}

// The observation record of the task's 52 values.
io::Map obs_record(const float* obs) {
  io::Map r;
  r.put("obs", std::vector<double>(obs, obs + task::kObsSize));
  return r;
}

}  // namespace

TEST(LockstepController, TheSimulatorsStatesGiveTheTasksObservationsAndTheControllersActions) {
  for (const bool commands : {false, true}) {
    Episode e;
    control::PolicyController in_process(student());
    in_process.reset();
    control::PolicyController outside(student());
    LockstepController lockstep(outside);
    const msgpack::object_handle header = test::unpack(sim_header(e.env->world(), e.piece->goal.center));
    lockstep.read_header(io::Fields(header.get(), "header"));
    for (int step = 0; step < 60; ++step) {
      // wheely-sim's record of this state: the sensors and the base pose (or, instead of the pose, the commands).
      io::Map r = sim::state_record(e.env->world(), sim::StepLabels{}, nullptr);
      if (commands) {
        r.put("goal_distance", e.env->goal_distance());
        const sim::State& s = e.env->world().state();
        r.put("heading_error", task::heading_error(e.piece->goal.center, s.base_pos, s.base_quat));
      }
      double action[task::kActionSize];
      ASSERT_TRUE(answer(lockstep, r, action));
      ASSERT_EQ(std::memcmp(lockstep.observation(), e.env->observation(), sizeof(float) * task::kObsSize), 0)
          << "step " << step << (commands ? " (commands)" : " (pose)");
      float want[task::kActionSize];
      in_process.act(e.env->observation(), e.env->world().state().t, want);
      float applied[task::kActionSize];
      for (int k = 0; k < task::kActionSize; ++k) {
        ASSERT_EQ(action[k], static_cast<double>(want[k])) << "step " << step << " joint " << k;
        applied[k] = static_cast<float>(action[k]);
      }
      if (e.env->step(applied).done) break;
    }
  }
}

TEST(LockstepController, AnEpisodeStartMarkerResetsItsHistoryAndNothingElseDoes) {
  Episode e;
  std::vector<std::vector<float>> observations;
  for (int step = 0; step < 30; ++step) {
    observations.emplace_back(e.env->observation(), e.env->observation() + task::kObsSize);
    std::vector<float> zero(task::kActionSize, 0.5f);
    e.env->step(zero.data());
  }
  // The same observations twice: the second pass begins with a marker (step 0 or reset), or with none.
  auto second_pass_matches = [&](const char* marker) {
    control::PolicyController c(student());
    LockstepController lockstep(c);
    std::vector<std::array<double, task::kActionSize>> first(observations.size());
    for (int pass = 0; pass < 2; ++pass)
      for (size_t i = 0; i < observations.size(); ++i) {
        io::Map r = obs_record(observations[i].data());
        if (i == 0 && pass == 1 && std::string(marker) == "step") r.put("step", 0);
        if (i == 0 && pass == 1 && std::string(marker) == "reset") r.put("reset", true);
        if (i > 0 || pass == 0) r.put("step", static_cast<long long>(i + 1));
        std::array<double, task::kActionSize> a{};
        EXPECT_TRUE(answer(lockstep, r, a.data()));
        if (pass == 0) first[i] = a;
        else if (a != first[i]) return false;
      }
    return true;
  };
  EXPECT_TRUE(second_pass_matches("step"));
  EXPECT_TRUE(second_pass_matches("reset"));
  // Without a marker the student's history runs on from the first pass: it acts otherwise.
  EXPECT_FALSE(second_pass_matches("none"));
}

TEST(LockstepController, BadRecordsAndHeadersAreErrorsNamingTheField) {
  Episode e;
  control::PolicyController c(student());
  LockstepController lockstep(c);
  double a[task::kActionSize];
  io::Map short_obs;
  short_obs.put("obs", std::vector<double>{1, 2, 3});
  EXPECT_EQ(test::error_of([&] { answer(lockstep, short_obs, a); }),
            "in: field 'obs': expected an array of 52 numbers, got 3");
  io::Map only_gyro;
  only_gyro.put("imu_ang_vel", std::vector<double>{0, 0, 0});
  EXPECT_EQ(test::error_of([&] { answer(lockstep, only_gyro, a); })
                .rfind("in: field 'projected_gravity': expected to be present", 0),
            0u);
  // Sensors without commands, and no goal in the header to make them from the pose.
  io::Map sensors = sim::state_record(e.env->world(), sim::StepLabels{}, nullptr);
  EXPECT_EQ(test::error_of([&] { answer(lockstep, sensors, a); })
                .rfind("in: field 'goal_distance': expected to be present", 0),
            0u);
  io::Map wrapped = sim::state_record(e.env->world(), sim::StepLabels{}, nullptr);
  wrapped.put("goal_distance", 1.0).put("heading_error", 4.0);
  EXPECT_EQ(test::error_of([&] { answer(lockstep, wrapped, a); }),
            "in: field 'heading_error': expected radians from -pi to pi");
  // The simulator's blown-up state is not answered: its next record starts a new episode.
  io::Map blown = obs_record(e.env->observation());
  blown.put("blown_up", true);
  EXPECT_FALSE(answer(lockstep, blown, a));

  auto header_error = [&](const io::Map& h) {
    const msgpack::object_handle o = test::unpack(h);
    return test::error_of([&] { lockstep.read_header(io::Fields(o.get(), "sim: header")); });
  };
  EXPECT_EQ(header_error(sim_header(e.env->world(), e.piece->goal.center)), "");
  sim::SimConfig other = student()->setup.sim;
  other.wheel_action_scale = 0.25;
  sim::World slow_wheels(student()->setup.model, other, sim::Ground::plane(0));
  EXPECT_EQ(header_error(sim::trajectory_header(slow_wheels)),
            "sim: header: 'control.wheel_action_scale' is 0.25, the controller's 5: expected the settings the controller "
            "was trained with (wheely-sim --wheel-action-scale 5)");
  other = student()->setup.sim;
  other.decimation = 2;
  sim::World fast(student()->setup.model, other, sim::Ground::plane(0));
  EXPECT_EQ(header_error(sim::trajectory_header(fast)),
            "sim: header: 'control_dt' is 0.01, the controller's 0.02: expected the settings the controller was trained "
            "with (wheely-sim --dt 0.005 --decimation 4)");
  io::Map names;
  names.put("joint_names", std::vector<std::string>{"FL_HU"});
  EXPECT_EQ(header_error(names), "sim: header: 'joint_names' has 1 joints, the controller's 16");
}
