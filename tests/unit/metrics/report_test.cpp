// metrics refuses records its inputs cannot hold: levels outside the stream's own table, negative energy, a
// joint_torque of the wrong length, NaN or decreasing iterations; each error names the input, byte and field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/stream.hpp"
#include "metrics/analysis.hpp"
#include "metrics/report.hpp"
#include "../test_support.hpp"

using namespace wh;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("wheely_report_" + std::to_string(::getpid()) + "_" + name)).string();
}

// A rollout stream on a two-level table with the given records.
std::string rollout_stream(const std::string& name, const std::vector<io::Map>& records) {
  io::StreamHeader h;
  h.format = metrics::kRolloutFormat;
  h.version_minor = 3;
  h.producer = "report_test";
  std::vector<io::Map> levels{io::Map().put("level", 1), io::Map().put("level", 2)};
  h.extra.put("terrain", io::Map().put("levels", levels));
  h.extra.put("joint_names", std::vector<std::string>(16, "j"));
  const std::string path = temp_path(name);
  io::Writer w(path);
  w.write_header(h);
  for (const io::Map& r : records) w.write(r);
  w.commit();
  return path;
}

io::Map episode(int level, double energy) {
  io::Map m;
  m.put("kind", "episode").put("terrain", "stairs").put("direction", "up").put("level", level).put("success", true);
  m.put("fell", false).put("duration", 3.0).put("distance_covered", 2.0).put("final_distance", 0.1);
  m.put("mean_speed", 0.6).put("max_speed", 1.0).put("energy", energy).put("mean_torque", 0.3);
  return m;
}

io::Map step(size_t joints) {
  io::Map m;
  m.put("kind", "step").put("episode", 0).put("t", 0.02).put("base_pos", std::vector<double>{0, 0, 0.3});
  m.put("base_lin_vel", std::vector<double>{0.5, 0, 0}).put("joint_torque", std::vector<double>(joints, 0.1));
  m.put("power", 2.0);
  return m;
}

std::string trainlog(const std::string& name, const std::vector<io::Map>& records) {
  io::StreamHeader h;
  h.format = metrics::kTrainLogFormat;
  h.version_minor = io::kTrainLogMinor;
  h.producer = "report_test";
  const std::string path = temp_path(name);
  io::Writer w(path);
  w.write_header(h);
  for (const io::Map& r : records) w.write(r);
  w.commit();
  return path;
}

io::Map iteration(const io::Map& it) {
  io::Map m = it;
  m.put("mean_reward", 1.0).put("success_rate", 0.5).put("mean_level", 1.5);
  return m;
}

// The message a report gives on the input, or "" when it succeeds.
std::string error_of(const std::function<std::string(const metrics::ReportOptions&)>& report, const std::string& path) {
  metrics::ReportOptions o;
  o.inputs = {path};
  return test::error_of([&] { report(o); });
}

}  // namespace

TEST(MetricsRecords, GoodRecordsAreAccepted) {
  EXPECT_EQ(error_of(metrics::report_success, rollout_stream("good.mp", {episode(2, 5.0)})), "");
  EXPECT_EQ(error_of(metrics::report_series, rollout_stream("steps.mp", {step(16), step(16)})), "");
  EXPECT_EQ(error_of(metrics::report_curve, trainlog("log.mp", {iteration(io::Map().put("iteration", 1)),
                                                                 iteration(io::Map().put("iteration", 2))})),
            "");
}

TEST(MetricsRecords, ImpossibleEpisodesNameTheRecordAndField) {
  std::string e = error_of(metrics::report_success, rollout_stream("level.mp", {episode(2, 5.0), episode(12, 5.0)}));
  EXPECT_NE(e.find("field 'level': expected a level of the stream's own table (1 to 2), got 12"), std::string::npos) << e;
  EXPECT_NE(e.find("level.mp: byte "), std::string::npos) << e;
  e = error_of(metrics::report_success, rollout_stream("energy.mp", {episode(1, -3.0)}));
  EXPECT_NE(e.find("field 'energy': expected a finite number >= 0"), std::string::npos) << e;
}

TEST(MetricsRecords, JointTorqueOfTheWrongLengthIsRefused) {
  std::string e = error_of(metrics::report_series, rollout_stream("torque.mp", {step(16), step(3)}));
  EXPECT_NE(e.find("field 'joint_torque': expected 16 numbers (one per joint of the header's joint_names), got 3"),
            std::string::npos)
      << e;
}

TEST(MetricsRecords, TrainingLogIterationsMustBeWholeAndIncrease) {
  std::string e = error_of(metrics::report_curve, trainlog("nan.mp", {iteration(io::Map().put("iteration", NAN))}));
  EXPECT_NE(e.find("field 'iteration': expected a whole number of iterations >= 1"), std::string::npos) << e;
  e = error_of(metrics::report_curve, trainlog("down.mp", {iteration(io::Map().put("iteration", 5)),
                                                           iteration(io::Map().put("iteration", 4))}));
  EXPECT_NE(e.find("field 'iteration': expected iterations that increase (after 5), got 4"), std::string::npos) << e;
}

TEST(MetricsRecords, EpisodesCarryTheirLevelsPhysicalDifficulty) {
  io::StreamHeader h;
  h.format = metrics::kRolloutFormat;
  h.version_minor = 3;
  h.producer = "report_test";
  std::vector<io::Map> levels{
      io::Map().put("level", 1).put("stair_step_height_m", 0.08).put("smooth_slope_deg", 11.5).put("rough_slope_deg", 12.0)};
  h.extra.put("terrain", io::Map().put("levels", levels));
  h.extra.put("joint_names", std::vector<std::string>(16, "j"));
  const std::string path = temp_path("physical.mp");
  io::Writer w(path);
  w.write_header(h);
  for (const char* terrain : {"stairs", "slope", "rough", "flat"}) {
    io::Map e;  // episode(), on this terrain
    e.put("kind", "episode").put("terrain", terrain).put("direction", "up").put("level", 1).put("success", true);
    e.put("fell", false).put("duration", 3.0).put("distance_covered", 2.0).put("final_distance", 0.1);
    e.put("mean_speed", 0.6).put("max_speed", 1.0).put("energy", 1.0).put("mean_torque", 0.3);
    w.write(e);
  }
  w.commit();
  const std::vector<metrics::Episode> es = metrics::read_episodes({path}, {});
  std::filesystem::remove(path);
  ASSERT_EQ(es.size(), 4u);
  EXPECT_DOUBLE_EQ(es[0].difficulty, 8.0);   // step height in cm
  EXPECT_DOUBLE_EQ(es[1].difficulty, 11.5);  // smooth slope, degrees
  EXPECT_DOUBLE_EQ(es[2].difficulty, 12.0);  // rough slope, degrees
  EXPECT_TRUE(std::isnan(es[3].difficulty)); // flat ground has no unit but its level
}
