// Policy files: the layout docs/formats.md gives ("## wheely.policy") read back and run by hand, batched
// inference equal to one environment at a time, and corrupt files refused with one line naming the field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/cli.hpp"
#include "control/policy.hpp"
#include "core/error.hpp"
#include "io/stream.hpp"
#include "robot/wheely.hpp"
#include "task/goal_env.hpp"
#include "task/settings.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::control;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Parts {
  nn::MlpSpec spec{task::kObsSize, {24, 12}, task::kActionSize, nn::Activation::elu};
  std::vector<std::string> obs_names, act_names;
  bool normalize = true;
  bool unfed_normalizer = false;  // a normaliser that saw no sample (count 0)
};

// A randomly initialised policy in exactly the wheely.policy layout; the network and normaliser are returned too.
std::string write_policy(const std::string& name, nn::Mlp& actor, nn::RunningNormalizer& norm, Parts parts = {}) {
  Rng rng(11);
  actor = nn::Mlp(parts.spec);
  actor.init(rng);
  norm = nn::RunningNormalizer(task::kObsSize);
  nn::Matrix batch(task::kObsSize, 40);
  for (int j = 0; j < batch.cols(); ++j)
    for (int i = 0; i < batch.rows(); ++i) batch(i, j) = static_cast<float>(0.3 * i + (1 + 0.1 * i) * rng.normal());
  if (!parts.unfed_normalizer) norm.update(batch);
  if (parts.obs_names.empty()) parts.obs_names.assign(task::observation_names().begin(), task::observation_names().end());
  if (parts.act_names.empty()) parts.act_names.assign(robot::wheely_joint_names().begin(), robot::wheely_joint_names().end());
  io::StreamHeader h;
  h.format = "wheely.policy";
  h.producer = "policy_test";
  io::Map body, robot;
  robot.put("name", "wheely").put("urdf", read_text(app::share_path("robots/wheely.urdf")));
  body.put("robot", robot);
  body.put("sim", task::to_map(sim::SimConfig{}));
  body.put("task", task::to_map(task::TaskConfig{}));
  body.put("observation_names", parts.obs_names).put("action_names", parts.act_names);
  body.put("normalize_obs", parts.normalize).put("normalizer", norm.to_map());
  body.put("actor", actor.to_map());
  body.put("action_std", std::vector<float>(task::kActionSize, 0.5f));
  io::Map training;
  training.put("terrain", "stairs-up").put("iterations", 3).put("samples", 100).put("seed", 1);
  body.put("training", training);
  const std::string path = wh::test::temp_dir("policy_test") + "/" + name + ".policy";
  io::write_object_file(path, h, body);
  return path;
}

// The policy by hand: normalise in float32, then each layer y = W x + b from the flat parameter array.
std::vector<float> by_hand(const nn::Mlp& actor, const nn::RunningNormalizer& norm, const float* obs, bool normalize) {
  std::vector<float> x(obs, obs + task::kObsSize);
  if (normalize) {
    const Eigen::VectorXd var = norm.variance();
    for (int i = 0; i < task::kObsSize; ++i) {
      const double v = (x[i] - norm.mean()[i]) / (std::sqrt(var[i]) + norm.config().eps);
      x[i] = static_cast<float>(std::clamp(v, -norm.config().clip, norm.config().clip));
    }
  }
  const float* p = actor.params();
  std::vector<int> sizes{actor.spec().inputs};
  for (int hdim : actor.spec().hidden) sizes.push_back(hdim);
  sizes.push_back(actor.spec().outputs);
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    const int in = sizes[l], out = sizes[l + 1];
    const float* w = p;       // out x in, column-major
    const float* b = p + static_cast<size_t>(in) * out;
    std::vector<float> y(out);
    for (int r = 0; r < out; ++r) {
      double acc = b[r];
      for (int c = 0; c < in; ++c) acc += static_cast<double>(w[static_cast<size_t>(c) * out + r]) * x[c];
      const bool hidden = l + 2 < sizes.size();
      y[r] = static_cast<float>(hidden ? (acc > 0 ? acc : std::expm1(acc)) : acc);
    }
    p = b + out;
    x = y;
  }
  return x;
}

std::array<float, task::kObsSize> some_obs(uint64_t seed) {
  Rng r(seed);
  std::array<float, task::kObsSize> o{};
  for (float& v : o) v = static_cast<float>(r.uniform(-2, 2));
  return o;
}

}  // namespace

TEST(Policy, ReadsTheFileAndActsAsTheNetworkByHand) {
  nn::Mlp actor;
  nn::RunningNormalizer norm;
  const std::string path = write_policy("hand", actor, norm);
  auto p = read_policy(path);
  EXPECT_EQ(p->setup.name, "hand");
  EXPECT_EQ(p->trained_on, "stairs-up");
  EXPECT_EQ(p->setup.model->name, "wheely");
  EXPECT_EQ(p->setup.model->joints.size(), 16u);
  EXPECT_EQ(p->action_std.size(), 16u);
  PolicyController c(p);
  for (uint64_t s = 1; s <= 5; ++s) {
    const auto obs = some_obs(s);
    std::array<float, task::kActionSize> a{};
    c.act(obs.data(), 0.0, a.data());
    const std::vector<float> want = by_hand(actor, norm, obs.data(), true);
    for (int k = 0; k < task::kActionSize; ++k) EXPECT_NEAR(a[k], want[k], 1e-5) << k;
  }
}

TEST(Policy, WithoutNormalisationFeedsRawObservations) {
  nn::Mlp actor;
  nn::RunningNormalizer norm;
  Parts parts;
  parts.normalize = false;
  PolicyController c(read_policy(write_policy("raw", actor, norm, parts)));
  const auto obs = some_obs(9);
  std::array<float, task::kActionSize> a{};
  c.act(obs.data(), 0.0, a.data());
  const std::vector<float> want = by_hand(actor, norm, obs.data(), false);
  for (int k = 0; k < task::kActionSize; ++k) EXPECT_NEAR(a[k], want[k], 1e-5);
}

TEST(Policy, BatchEqualsOneAtATimeAndClonesAgree) {
  nn::Mlp actor;
  nn::RunningNormalizer norm;
  auto p = read_policy(write_policy("batch", actor, norm));
  PolicyController batched(p, 8);
  std::vector<float> obs;
  for (uint64_t s = 0; s < 5; ++s) {
    const auto o = some_obs(100 + s);
    obs.insert(obs.end(), o.begin(), o.end());
  }
  std::vector<float> all(5 * task::kActionSize);
  batched.act_batch(obs.data(), 5, all.data());
  auto clone = batched.clone();
  for (int e = 0; e < 5; ++e) {
    std::array<float, task::kActionSize> one{};
    clone->act(obs.data() + e * task::kObsSize, 0.0, one.data());
    for (int k = 0; k < task::kActionSize; ++k) EXPECT_NEAR(all[e * task::kActionSize + k], one[k], 1e-5);
  }
  EXPECT_THROW(batched.act_batch(obs.data(), 9, all.data()), Error);
}

TEST(Policy, RefusesCorruptFiles) {
  nn::Mlp actor;
  nn::RunningNormalizer norm;
  auto expect_error = [](const std::string& path, const std::string& part) {
    try {
      read_policy(path);
      ADD_FAILURE() << path << ": accepted";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  };
  Parts wrong_obs;
  wrong_obs.obs_names.assign(task::observation_names().begin(), task::observation_names().end());
  std::swap(wrong_obs.obs_names[0], wrong_obs.obs_names[1]);
  expect_error(write_policy("obs", actor, norm, wrong_obs), "observation_names");
  Parts short_actions;
  short_actions.spec.outputs = 15;
  expect_error(write_policy("act", actor, norm, short_actions), "actor");
  // A normaliser that saw no sample would divide every observation by its eps.
  Parts unfed;
  unfed.unfed_normalizer = true;
  expect_error(write_policy("unfed", actor, norm, unfed), "normalizer");
  const std::string good = write_policy("good", actor, norm);
  const std::string bytes = read_text(good);
  const std::string cut = wh::test::temp_dir("policy_test") + "/cut.policy";
  std::ofstream(cut) << bytes.substr(0, bytes.size() / 2);
  expect_error(cut, "cut.policy");
  expect_error(wh::test::temp_dir("policy_test") + "/missing.policy", "cannot open");
  // Another format entirely.
  io::StreamHeader h;
  h.format = "wheely.terrain";
  h.producer = "policy_test";
  const std::string other = wh::test::temp_dir("policy_test") + "/terrain.policy";
  io::write_object_file(other, h, io::Map{});
  expect_error(other, "wheely.policy");
}

TEST(Policy, StudentKeepsItsOwnHistoryAndRestartsItOnReset) {
  // A student reading 2 earlier frames 2 control steps apart through a convolution of 3 filters over 2 frames.
  nn::ConvMlpSpec spec;
  spec.frame_rows = task::kObsSize;
  spec.frames = 3;
  spec.channels = 3;
  spec.kernel = 2;
  spec.stride = 1;
  spec.hidden = {8};
  spec.outputs = task::kActionSize;
  nn::ConvMlp net(spec);
  Rng rng(21);
  net.init(rng);
  nn::Mlp unused;
  nn::RunningNormalizer norm;
  const std::string plain = write_policy("student-base", unused, norm);
  // The plain file's fields, with the student's history, convolution and head in place of its actor.
  io::Reader in(plain, "wheely.policy", 1);
  io::Map body;
  const msgpack::object& h = in.header().object();
  for (uint32_t i = 0; i < h.via.map.size; ++i) {
    const std::string key(h.via.map.ptr[i].key.via.str.ptr, h.via.map.ptr[i].key.via.str.size);
    if (key == "actor" || key == "format" || key == "version" || key == "producer" || key == "args") continue;
    body.put(key, h.via.map.ptr[i].val);
  }
  body.put("history", io::Map().put("frames", 2).put("stride", 2));
  body.put("encoder", net.conv_map());
  body.put("actor", net.head().to_map());
  const std::string path = wh::test::temp_dir("policy_test") + "/student.policy";
  io::StreamHeader sh;
  sh.format = "wheely.policy";
  sh.producer = "policy_test";
  io::write_object_file(path, sh, body);

  auto p = read_policy(path);
  ASSERT_TRUE(p->student);
  EXPECT_EQ(p->history.frames, 2);
  EXPECT_EQ(p->history.stride, 2);
  PolicyController c(p);
  // Normalised observations o1..o5; at step t the input is [n(o_t), n(o_{t-2}), n(o_{t-4})], the first
  // observation standing in for those before the episode.
  std::vector<std::array<float, task::kObsSize>> seen;
  auto normalised = [&](const std::array<float, task::kObsSize>& o) {
    nn::Matrix out(task::kObsSize, 1);
    norm.normalize(nn::ConstMatrixMap(o.data(), task::kObsSize, 1), out);
    return out;
  };
  for (int round = 0; round < 2; ++round) {
    seen.clear();
    c.reset();
    for (int t = 0; t < 5; ++t) {
      seen.push_back(some_obs(100 + static_cast<uint64_t>(t) + 10 * static_cast<uint64_t>(round)));
      std::array<float, task::kActionSize> a{};
      c.act(seen.back().data(), 0.0, a.data());
      nn::Matrix x(3 * task::kObsSize, 1);
      for (int f = 0; f < 3; ++f)
        x.block(f * task::kObsSize, 0, task::kObsSize, 1) = normalised(seen[static_cast<size_t>(std::max(0, t - 2 * f))]);
      const nn::Matrix want = net.forward(x);
      for (int k = 0; k < task::kActionSize; ++k) EXPECT_NEAR(a[k], want(k, 0), 1e-5) << "round " << round << " step " << t;
    }
  }
  std::array<float, 2 * task::kObsSize> two{};
  std::array<float, 2 * task::kActionSize> out{};
  PolicyController batch(p, 2);
  EXPECT_THROW(batch.act_batch(two.data(), 2, out.data()), Error);
}
