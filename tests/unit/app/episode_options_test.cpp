// The evaluation programs' episode options (lib/app/episode_options): defaults, level and tile lists, shards,
// and the usage errors for bad values.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "app/episode_options.hpp"
#include "core/error.hpp"
#include "io/bad_value.hpp"

using namespace wh;
using namespace wh::app;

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

TEST(AppEpisodeOptions, DefaultsSelectEverything) {
  const EpisodeFlags f = parse({});
  EXPECT_EQ(f.terrain, "-");
  EXPECT_TRUE(f.options.levels.empty());
  EXPECT_TRUE(f.options.tiles.empty());
  EXPECT_EQ(f.options.shards, eval::RolloutOptions{}.shards);
  EXPECT_EQ(f.options.shard, eval::RolloutOptions{}.shard);
  EXPECT_EQ(f.output.output, io::OutputOptions{}.output);
  EXPECT_FALSE(f.output.json);
}

TEST(AppEpisodeOptions, ListsShardsAndValuesArrive) {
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

TEST(AppEpisodeOptions, BadValuesAreUsageErrors) {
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

TEST(AppEpisodeOptions, RandomisationRangesArriveOrAreRefused) {
  EXPECT_FALSE(parse({}).options.friction_range.has_value());
  EXPECT_FALSE(parse({}).options.added_mass_range.has_value());
  const EpisodeFlags f = parse({"--friction-range", "0.25,0.5", "--added-mass-range", "1,1.5"});
  EXPECT_EQ(*f.options.friction_range, (std::array<double, 2>{0.25, 0.5}));
  EXPECT_EQ(*f.options.added_mass_range, (std::array<double, 2>{1.0, 1.5}));
  EXPECT_EQ(*parse({"--added-mass-range", "0,0"}).options.added_mass_range, (std::array<double, 2>{0.0, 0.0}));
  for (const char* bad : {"", "0.5", "0.5,", "a,b", "0.5,1x", "0.5 1", "nan,1"})
    EXPECT_EQ(usage_error({"--friction-range", bad}),
              std::string("friction-range '") + bad + "': expected LO,HI (e.g. 0.25,1.25)") << bad;
  EXPECT_EQ(usage_error({"--friction-range", "1,0.5"}), "friction-range '1,0.5': expected 0.01 <= LO <= HI <= 10");
  EXPECT_EQ(usage_error({"--friction-range", "0,0.5"}), "friction-range '0,0.5': expected 0.01 <= LO <= HI <= 10");
  EXPECT_EQ(usage_error({"--added-mass-range", "-1,1"}), "added-mass-range '-1,1': expected 0 <= LO <= HI <= 100");
  EXPECT_EQ(bad_value_key({"--added-mass-range", "2,1"}), "added-mass-range");
}

TEST(AppEpisodeOptions, EpisodeCountsAndSpansHaveBoundsThatKeepStepCountsExact) {
  // Past these a run never ended (1e9 episodes), took 15.6 GB (a 1e6 s window) or overflowed its seconds-to-steps
  // conversion into one-step episodes and windows (1e308 s), with exit status 0.
  // The count is refused as it is parsed, past its type too (CLI11's "Could not convert" named no bound).
  const std::string count = "parse: --episodes-per-tile: expected 1 to 100000, got ";
  EXPECT_EQ(usage_error({"--episodes-per-tile", "1000000000"}), count + "1000000000");
  EXPECT_EQ(usage_error({"--episodes-per-tile", "0"}), count + "0");
  EXPECT_EQ(usage_error({"--episodes-per-tile", "100000000000000000000"}), count + "'100000000000000000000'");
  for (const char* length : {"1e308", "3601", "0.01", "-1", "nan"}) {
    EXPECT_NE(usage_error({"--episode-length", length}).find("': expected 0.02 to 3600 seconds (0: the controller's own), "
                                                              "as ppo-train's"),
              std::string::npos)
        << length;
    EXPECT_EQ(bad_value_key({"--episode-length", length}), "episode-length") << length;
  }
  for (const char* window : {"1e308", "1e9", "1e6", "61"})
    EXPECT_EQ(bad_value_key({"--history", window, "--history-every", "1"}), "history") << window;
  EXPECT_EQ(usage_error({"--history", "1e6"}),
            "history '1e+06': expected a window of more than 0 and at most 60 seconds");
  EXPECT_EQ(bad_value_key({"--history", "0", "--history-every", "1"}), "history");
  EXPECT_EQ(usage_error({"--history-every", "1e308"}), "history-every '1e+308': expected 0 (none) to 3600 seconds");
  // The bounds themselves, and 0 for the controller's own length and for no windows.
  const EpisodeFlags f = parse({"--episodes-per-tile", "100000", "--episode-length", "3600", "--history", "60",
                                "--history-every", "3600"});
  EXPECT_EQ(f.options.episodes_per_tile, 100000);
  EXPECT_EQ(f.options.episode_length, 3600);
  EXPECT_EQ(parse({"--episode-length", "0", "--history-every", "0"}).options.episode_length, 0);
}
