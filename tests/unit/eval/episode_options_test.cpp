// The evaluation programs' episode options (lib/eval/episode_options): defaults, level and tile lists, shards,
// and the usage errors for bad values.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "eval/episode_options.hpp"
#include "io/bad_value.hpp"
#include "io/error.hpp"

using namespace wh;
using namespace wh::eval;

namespace {

// Parses args (without the program name) into fresh flags and finishes them.
EpisodeFlags parse(std::vector<std::string> args) {
  CLI::App app;
  EpisodeFlags f;
  add_episode_options(app, f);
  std::vector<std::string> argv{"rollout"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<const char*> p;
  for (const std::string& a : argv) p.push_back(a.c_str());
  app.parse(static_cast<int>(p.size()), p.data());
  finish_episode_options(app, f);
  return f;
}

std::string usage_error(std::vector<std::string> args) {
  try {
    parse(std::move(args));
  } catch (const UsageError& e) {
    return e.what();
  } catch (const CLI::ParseError& e) {
    return std::string("parse: ") + e.what();
  }
  return "";
}

// The key of the setting the library refused (a wh::BadValue), or "" when parsing throws no BadValue.
std::string bad_value_key(std::vector<std::string> args) {
  try {
    parse(std::move(args));
  } catch (const BadValue& e) {
    return e.key;
  } catch (const std::exception&) {
  }
  return "";
}

}  // namespace

TEST(EvalEpisodeOptions, DefaultsSelectEverything) {
  const EpisodeFlags f = parse({});
  EXPECT_EQ(f.terrain, "-");
  EXPECT_TRUE(f.options.levels.empty());
  EXPECT_TRUE(f.options.tiles.empty());
  EXPECT_EQ(f.options.shards, RolloutOptions{}.shards);
  EXPECT_EQ(f.options.shard, RolloutOptions{}.shard);
  EXPECT_EQ(f.output.output, io::OutputOptions{}.output);
  EXPECT_FALSE(f.output.json);
}

TEST(EvalEpisodeOptions, ListsShardsAndValuesArrive) {
  const EpisodeFlags f = parse({"--terrain", "t.mp", "--levels", "6,8-10", "--tiles", "0-2,7", "--shard", "1/4",
                                "--seed", "9", "--episodes-per-tile", "3", "--summary-only", "-o", "r.mp", "--json"});
  EXPECT_EQ(f.terrain, "t.mp");
  EXPECT_EQ(f.options.levels, (std::vector<int>{6, 8, 9, 10}));
  EXPECT_EQ(f.options.tiles, (std::vector<int>{0, 1, 2, 7}));
  EXPECT_EQ(f.options.shard, 1);
  EXPECT_EQ(f.options.shards, 4);
  EXPECT_EQ(f.options.seed, 9u);
  EXPECT_EQ(f.options.episodes_per_tile, 3);
  EXPECT_TRUE(f.options.summary_only);
  EXPECT_EQ(f.output.output, "r.mp");
  EXPECT_TRUE(f.output.json);
}

TEST(EvalEpisodeOptions, BadValuesAreUsageErrors) {
  EXPECT_EQ(usage_error({"--levels", "0,1"}), "levels: levels start at 1");
  EXPECT_EQ(bad_value_key({"--levels", "0,1"}), "levels");
  for (const char* shard : {"4/4", "1", "-1/2", "1/0", "1/2x", "a/b"}) {
    EXPECT_EQ(usage_error({"--shard", shard}),
              std::string("shard '") + shard + "': expected I/N with 0 <= I < N (e.g. 0/4)");
    EXPECT_EQ(bad_value_key({"--shard", shard}), "shard") << shard;
  }
  EXPECT_NE(usage_error({"--levels", "x"}), "");
  EXPECT_EQ(usage_error({"--tiles", ""}), "tiles '': expected a comma-separated list of integers such as 6,8,10");
  EXPECT_EQ(bad_value_key({"--tiles", ""}), "tiles");
  EXPECT_EQ(usage_error({"--threads", "100000"}).rfind("parse: ", 0), 0u);
}
