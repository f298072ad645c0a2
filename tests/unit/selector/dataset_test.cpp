// The selector's data (lib/selector/dataset): history windows of rollout streams subsampled to the rows the
// selector sees, labelled with their kind, episodes numbered over every input; inputs that disagree, and records
// that are not this version's, fail naming the file and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "io/bad_value.hpp"
#include "core/error.hpp"
#include "io/stream.hpp"
#include "selector/dataset.hpp"
#include "task/config.hpp"
#include "task/observation.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::selector;

namespace {

constexpr int kSteps = 10;

struct Window {
  const char* terrain;
  const char* direction;
  int level;
  long long episode;
  float base;  // obs[t][i] = base + 100 t + i
};

// A rollout stream of history records at control_dt, with this version's layout unless `layout` is given.
void write_stream(const std::string& path, const std::vector<Window>& windows, double control_dt = 0.02,
                  const task::ObsLayout* layout = nullptr, int obs_size = task::kObsSize, const char* robot = nullptr) {
  io::StreamHeader h;
  h.format = "wheely.rollout";
  h.version_major = 1;
  h.version_minor = 3;
  h.producer = "test";
  h.extra.put("control_dt", control_dt)
      .put("observation_layout", task::to_map(layout ? *layout : task::observation_layout(task::TaskConfig{})));
  if (robot) h.extra.put("robot", robot);
  io::Writer w(path);
  w.write_header(h);
  io::Map episode;
  episode.put("kind", "episode").put("episode", 0);
  w.write(episode);  // other records are skipped
  for (const Window& win : windows) {
    std::vector<float> obs(static_cast<size_t>(kSteps) * obs_size);
    for (int t = 0; t < kSteps; ++t)
      for (int i = 0; i < obs_size; ++i) obs[static_cast<size_t>(t * obs_size + i)] = win.base + static_cast<float>(100 * t + i);
    io::Map r;
    r.put("kind", "history").put("obs_size", obs_size).put("steps", kSteps).put("obs", obs);
    r.put("terrain", win.terrain).put("direction", win.direction).put("level", win.level);
    r.put("episode", win.episode).put("uniform", true);
    w.write(r);
  }
  w.commit();
}

std::string error_of(const std::vector<std::string>& inputs, double rate = 0.08) {
  return test::error_of([&] { read_histories(inputs, rate); });
}

}  // namespace

TEST(SelectorDataset, WindowsAreSubsampledLabelledAndNumberedOverInputs) {
  const std::string dir = test::temp_dir("dataset");
  write_stream(dir + "/a.mp", {{"flat", "none", 1, 5, 0}, {"stairs", "up", 3, 5, 1000}, {"slope", "down", 2, 9, 2000}});
  write_stream(dir + "/b.mp", {{"rough", "up", 4, 5, 3000}});
  const WindowSet s = read_histories({dir + "/a.mp", dir + "/b.mp"}, 0.08);  // every 4th of 10 steps: 1, 5, 9
  EXPECT_EQ(s.control_dt, 0.02);
  EXPECT_EQ(s.obs_size, task::kObsSize);
  EXPECT_EQ(s.shape.steps, kSteps);
  EXPECT_EQ(s.shape.every, 4);
  EXPECT_EQ(s.shape.rows(), 3);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s.width(), 3u * task::kObsSize);
  // Window 1's rows are steps 1, 5 and 9 of its history.
  const float* w1 = s.window(1);
  EXPECT_EQ(w1[0], 1000.f + 100.f * 1);
  EXPECT_EQ(w1[task::kObsSize + 7], 1000.f + 100.f * 5 + 7);
  EXPECT_EQ(w1[2 * task::kObsSize + 51], 1000.f + 100.f * 9 + 51);
  // Kinds as indices into all_kinds(): flat, stairs-up, slope-down, rough-up.
  EXPECT_EQ(s.kind, (std::vector<int>{0, 1, 4, 5}));
  EXPECT_EQ(s.level, (std::vector<int>{1, 3, 2, 4}));
  // Episode 5 of a, 9 of a and 5 of b are three episodes.
  EXPECT_EQ(s.episode, (std::vector<int>{0, 0, 1, 2}));
  EXPECT_EQ(s.uniform, (std::vector<uint8_t>{1, 1, 1, 1}));
  std::filesystem::remove_all(dir);
}

TEST(SelectorDataset, InputsThatDisagreeOrAreNotThisVersionsAreRefused) {
  const std::string dir = test::temp_dir("dataset_bad");
  write_stream(dir + "/a.mp", {{"flat", "none", 1, 0, 0}});
  write_stream(dir + "/dt.mp", {{"flat", "none", 1, 0, 0}}, 0.01);
  EXPECT_EQ(error_of({dir + "/a.mp", dir + "/dt.mp"}),
            dir + "/dt.mp: control_dt 0.010000 s, expected 0.020000 s like the first input");
  task::ObsLayout scaled = task::observation_layout(task::TaskConfig{});
  scaled.scale_dof_vel = 0.1;
  write_stream(dir + "/scaled.mp", {{"flat", "none", 1, 0, 0}}, 0.02, &scaled);
  EXPECT_EQ(error_of({dir + "/a.mp", dir + "/scaled.mp"}),
            dir + "/scaled.mp: observations differ from the first input's: observation scale dof_vel 0.1 against 0.05");
  task::ObsLayout short_layout = task::observation_layout(task::TaskConfig{});
  short_layout.names.pop_back();
  write_stream(dir + "/short.mp", {{"flat", "none", 1, 0, 0}}, 0.02, &short_layout, task::kObsSize - 1);
  EXPECT_EQ(error_of({dir + "/short.mp"}), dir + "/short.mp: histories of 51 observations, expected this version's 52 "
                                                 "(51 observations against 52)");
  write_stream(dir + "/kind.mp", {{"flat", "up", 1, 0, 0}});
  const std::string kind = error_of({dir + "/kind.mp"});
  EXPECT_EQ(kind.rfind(dir + "/kind.mp", 0), 0u) << kind;
  EXPECT_NE(kind.find("field 'direction': expected one of the seven terrain kinds (flat has direction none)"),
            std::string::npos)
      << kind;
  // Histories of two robots: a selector serves one robot's experts.
  write_stream(dir + "/wheely.mp", {{"flat", "none", 1, 0, 0}}, 0.02, nullptr, task::kObsSize, "wheely");
  write_stream(dir + "/go2w.mp", {{"stairs", "up", 1, 0, 0}}, 0.02, nullptr, task::kObsSize, "go2w_description");
  EXPECT_EQ(error_of({dir + "/wheely.mp", dir + "/go2w.mp"}),
            dir + "/go2w.mp: histories of robot 'go2w_description', expected 'wheely' like the first input");
  EXPECT_EQ(read_histories({dir + "/go2w.mp"}, 0.08).robot, "go2w_description");
  // A control period no run gives, refused naming the header field: 0 made the window's rate infinite steps,
  // 1e308 s wrote a selector with window_s inf, 1e-300 s overflowed the rate's step count.
  write_stream(dir + "/dt0.mp", {{"flat", "none", 1, 0, 0}}, 0);
  EXPECT_EQ(error_of({dir + "/dt0.mp"}), dir + "/dt0.mp: header: field 'control_dt': expected a control period of "
                                              "1e-05 to 50 s (--dt times --decimation), got 0 (the control period "
                                              "the windows were taken at)");
  for (double dt : {1e308, 1e-300, 50.001, -0.02}) {
    write_stream(dir + "/dt.mp", {{"flat", "none", 1, 0, 0}}, dt);
    const std::string e = error_of({dir + "/dt.mp"});
    EXPECT_EQ(e.rfind(dir + "/dt.mp: header: field 'control_dt': expected a control period of 1e-05 to 50 s", 0), 0u)
        << e;
  }
  write_stream(dir + "/dt.mp", {{"flat", "none", 1, 0, 0}}, 50);
  EXPECT_EQ(read_histories({dir + "/dt.mp"}, 100).control_dt, 50);
  try {
    read_histories({dir + "/a.mp"}, 0);
    ADD_FAILURE() << "a zero rate was accepted";
  } catch (const BadValue& e) {
    EXPECT_EQ(e.key, "rate");
    EXPECT_STREQ(e.what(), "rate: expected a positive number of seconds");
  }
  std::filesystem::remove_all(dir);
}
