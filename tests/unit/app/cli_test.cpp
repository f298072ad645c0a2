// The programs' shared conventions (lib/app/cli): exit statuses for usage and runtime errors, long arguments cut in
// messages, --threads' range, the argument map stream headers record, the producer line and where share/ data is
// found.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <msgpack.hpp>

#include "app/cli.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "io/output_options.hpp"
#include "io/record.hpp"
#include "../test_support.hpp"

using namespace wh;
using namespace wh::app;

namespace {

// run_main over these arguments (argv[0] is the program); the exit status and what went to stderr.
struct Outcome {
  int status;
  std::string err;
};
Outcome run(CLI::App& app, std::vector<std::string> args, const std::function<int()>& body) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  testing::internal::CaptureStderr();
  const int status = run_main(app, "prog", static_cast<int>(argv.size()), argv.data(), body);
  return {status, testing::internal::GetCapturedStderr()};
}

// A flag's entry in an args map: a boolean, or its text ("true" set; "" or "false" unset).
bool flag_value(const msgpack::object& o) {
  if (o.type == msgpack::type::BOOLEAN) return o.via.boolean;
  EXPECT_EQ(o.type, msgpack::type::STR);
  const std::string s = o.as<std::string>();
  EXPECT_TRUE(s == "true" || s == "false" || s.empty()) << s;
  return s == "true";
}

}  // namespace

TEST(AppCli, ExitStatusesAndOneLineErrors) {
  {
    CLI::App app;
    setup_app(app, "prog", false);
    const Outcome r = run(app, {"prog"}, [] { return 0; });
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.err, "");
  }
  {
    CLI::App app;
    setup_app(app, "prog", false);
    const Outcome r = run(app, {"prog"}, []() -> int { throw UsageError("--levels: bad list"); });
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.err, "prog: --levels: bad list\n");
  }
  {
    CLI::App app;
    setup_app(app, "prog", false);
    const Outcome r = run(app, {"prog"}, []() -> int { throw Error("in.mp: cannot open: No such file or directory"); });
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.err, "prog: in.mp: cannot open: No such file or directory\n");
  }
  {
    CLI::App app;
    setup_app(app, "prog", false);
    bool ran = false;
    const Outcome r = run(app, {"prog", "--no-such-flag"}, [&] {
      ran = true;
      return 0;
    });
    EXPECT_EQ(r.status, 2);
    EXPECT_FALSE(ran);
    EXPECT_EQ(r.err.rfind("prog: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("(see prog --help)\n"), std::string::npos) << r.err;
  }
  {
    CLI::App app;
    setup_app(app, "prog", false);
    const Outcome r = run(app, {"prog"}, [] { return 7; });
    EXPECT_EQ(r.status, 7);
  }
}

TEST(AppCli, LongArgumentsAreEchoedCutButPathsWhole) {
  const std::string huge(100000, '7');
  {
    // CLI11's words: "--n: Value 777... could not be converted".
    CLI::App app;
    setup_app(app, "prog", false);
    int n = 0;
    app.add_option("--n", n);
    const Outcome r = run(app, {"prog", "--n", huge + "x"}, [] { return 0; });
    EXPECT_EQ(r.status, 2);
    EXPECT_LT(r.err.size(), 300u) << r.err.size();
    EXPECT_NE(r.err.find(std::string(80, '7') + "... (100001 bytes)"), std::string::npos) << r.err.substr(0, 300);
  }
  {
    // The library's, with --key=value spelt in one argument; a path, however long, stays whole.
    CLI::App app;
    setup_app(app, "prog", false);
    std::string spec, file;
    app.add_option("--spec", spec);
    app.add_option("file", file);
    const std::string dir = std::filesystem::temp_directory_path().string() + "/" + std::string(100, 'd');
    std::filesystem::create_directories(dir);
    const std::string path = dir + "/missing.mp";
    const Outcome r = run(app, {"prog", "--spec=" + huge, path}, [&]() -> int {
      throw UsageError("course spec '" + spec + "' and " + path + ": no");
    });
    std::filesystem::remove_all(dir);
    EXPECT_EQ(r.err, "prog: course spec '" + std::string(80, '7') + "... (100000 bytes)' and " + path + ": no\n");
  }
}

TEST(AppCli, ThreadCountIsZeroToTheCap) {
  CLI::App app;
  setup_app(app, "prog", false);
  int threads = -1;
  app.add_option("--threads", threads)->check(thread_count());
  EXPECT_EQ(run(app, {"prog", "--threads", "0"}, [] { return 0; }).status, 0);
  EXPECT_EQ(threads, 0);
  EXPECT_EQ(run(app, {"prog", "--threads", std::to_string(kMaxThreads)}, [] { return 0; }).status, 0);
  EXPECT_EQ(threads, kMaxThreads);
  const Outcome over = run(app, {"prog", "--threads", std::to_string(kMaxThreads + 1)}, [] { return 0; });
  EXPECT_EQ(over.status, 2);
  EXPECT_NE(over.err.find(std::to_string(kMaxThreads + 1) + " threads: expected 0 (every core) to " +
                          std::to_string(kMaxThreads) + " (more threads than cores only wait)"),
            std::string::npos)
      << over.err;
  const Outcome word = run(app, {"prog", "--threads", "4x"}, [] { return 0; });
  EXPECT_EQ(word.status, 2);
  EXPECT_NE(word.err.find("--threads: expected a whole number, got '4x'"), std::string::npos) << word.err;
  EXPECT_EQ(run(app, {"prog", "--threads", "-1"}, [] { return 0; }).status, 2);
}

TEST(AppCli, ValuesAreTakenAsWrittenOrRefused) {
  // Every program's options, through run_main: what CLI11 took leniently is a usage error naming the option.
  CLI::App app;
  setup_app(app, "prog", false);
  std::string out = "-";
  bool on = true;
  uint64_t seed = 1;
  int n = 3;
  double x = 0.5;
  app.add_option("-o,--output", out);
  app.add_option("--on", on);
  app.add_option("--seed", seed);
  app.add_option("--n", n);
  app.add_option("--x", x);
  auto refused = [&](std::vector<std::string> args, const std::string& words) {
    args.insert(args.begin(), "prog");
    const Outcome r = run(app, args, [] { return 0; });
    EXPECT_EQ(r.status, 2) << args[1] << " " << args[2];
    EXPECT_NE(r.err.find(args[1] + ": " + words), std::string::npos) << r.err;
  };
  refused({"--output", ""}, "expected a value, got an empty string");
  refused({"--seed", ""}, "expected a value, got an empty string");
  refused({"--x", ""}, "expected a value, got an empty string");
  refused({"--on", "2"}, "expected true or false, got '2'");
  refused({"--on", "yes"}, "expected true or false, got 'yes'");
  refused({"--seed", "-1"}, "expected a whole number 0 to 18446744073709551615, got '-1'");
  refused({"--seed", "1e20"}, "expected a whole number 0 to 18446744073709551615, got '1e20'");
  refused({"--seed", "100000000000000000000"}, "expected a whole number 0 to 18446744073709551615, got 1000");
  refused({"--seed", "0x10"}, "expected a whole number 0 to 18446744073709551615, got '0x10'");
  refused({"--n", "1.5"}, "expected a whole number, got '1.5'");
  refused({"--x", "nan"}, "expected a finite number, got 'nan'");
  refused({"--x", "-inf"}, "expected a finite number, got '-inf'");
  // What is written is what is taken: plain decimal (CLI11 read "010" as octal 8), the largest seed whole.
  EXPECT_EQ(run(app, {"prog", "--seed", "18446744073709551615", "--n", "010", "--on", "false", "--x", "-2"},
                [] { return 0; }).status, 0);
  EXPECT_EQ(seed, 18446744073709551615ull);
  EXPECT_EQ(n, 10);
  EXPECT_FALSE(on);
  EXPECT_EQ(x, -2);
  EXPECT_EQ(run(app, {"prog", "--n", "-007"}, [] { return 0; }).status, 0);
  EXPECT_EQ(n, -7);
}

TEST(AppCli, AFlagGivenAValueTakesTrueOrFalseAndHelpWritesBooleansSo) {
  // CLI11 took any number for a flag (--json=2 set it), and -1, 0 and no as false, from a TOML file too.
  auto app_with = [](CLI::App& app, bool& json, bool& on) {
    setup_app(app, "prog", true);
    app.add_flag("--json", json, "JSON");
    app.add_option("--on", on, "On")->capture_default_str();
  };
  const std::string dir = wh::test::temp_dir("cli_flag_test");
  for (const std::string value : {"2", "-1", "0", "no", "yes", "1"}) {
    CLI::App app;
    bool json = false, on = true;
    app_with(app, json, on);
    const Outcome r = run(app, {"prog", "--json=" + value}, [] { return 0; });
    EXPECT_EQ(r.status, 2) << value;
    EXPECT_EQ(r.err, "prog: --json: expected true or false (or no value), got '" + value + "' (see prog --help)\n");
    CLI::App from_file;
    app_with(from_file, json, on);
    std::ofstream(dir + "/flag.toml") << "json = " << (value == "yes" ? "\"yes\"" : value) << "\n";
    const Outcome f = run(from_file, {"prog", "--config", dir + "/flag.toml"}, [] { return 0; });
    EXPECT_EQ(f.status, 2) << value;
    EXPECT_NE(f.err.find("--json: expected true or false (or no value), got '" + value + "'"), std::string::npos) << f.err;
  }
  for (const auto& [args, want] : std::vector<std::pair<std::vector<std::string>, bool>>{
           {{"prog"}, false}, {{"prog", "--json"}, true}, {{"prog", "--json=true"}, true}, {{"prog", "--json=false"}, false}}) {
    CLI::App app;
    bool json = args.size() > 1 && !want, on = true;  // set to what it should not be, where given
    app_with(app, json, on);
    EXPECT_EQ(run(app, args, [] { return 0; }).status, 0);
    EXPECT_EQ(json, want) << args.size();
  }
  CLI::App app;
  bool json = false, on = true;
  app_with(app, json, on);
  const std::string help = app.help();
  EXPECT_NE(help.find("--on BOOLEAN=true"), std::string::npos) << help;
  EXPECT_EQ(help.find("BOOLEAN=1"), std::string::npos) << help;
  std::filesystem::remove_all(dir);
}

TEST(AppCli, AConfigFilesKeysMustBeOptionsOfTheProgram) {
  // CLI11 ignored a key no option takes: a misspelt gamma left the run at its default.
  const std::string dir = wh::test::temp_dir("cli_config_test");
  double gamma = 0.99;
  int n = 1;
  auto app_with = [&](CLI::App& app) {
    setup_app(app, "prog", true);
    app.add_option("--gamma", gamma);
    app.add_option("-n,--iterations", n);
  };
  struct Case {
    std::string text, expect;
  };
  for (const Case& c : std::vector<Case>{
           {"iterations = 3\n# a comment\n\ngama = 0.9\n", ": line 4: unknown key 'gama'"},
           {"[ppo]\ngamma = 0.9\n", ": line 2: unknown key 'ppo.gamma'"},
           {"ppo.gamma = 0.9\n", ": line 1: unknown key 'ppo.gamma'"}}) {
    std::ofstream(dir + "/bad.toml") << c.text;
    CLI::App app;
    app_with(app);
    const Outcome r = run(app, {"prog", "--config", dir + "/bad.toml"}, [] { return 0; });
    EXPECT_EQ(r.status, 2) << c.text;
    EXPECT_EQ(r.err, "prog: " + dir + "/bad.toml" + c.expect + " (see prog --help)\n") << c.text;
  }
  // Long names and one-letter ones are taken.
  std::ofstream(dir + "/good.toml") << "gamma = 0.5\nn = 7\n";
  CLI::App app;
  app_with(app);
  EXPECT_EQ(run(app, {"prog", "--config", dir + "/good.toml"}, [] { return 0; }).status, 0);
  EXPECT_EQ(gamma, 0.5);
  EXPECT_EQ(n, 7);
  std::filesystem::remove_all(dir);
}

TEST(AppCli, WholeRangeSaysItsBounds) {
  CLI::App app;
  setup_app(app, "prog", false);
  long long e = -1;
  app.add_option("-e", e)->check(whole_range(0, 9));
  const Outcome r = run(app, {"prog", "-e", "-5"}, [] { return 0; });
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("-e: expected 0 to 9, got -5"), std::string::npos) << r.err;
  EXPECT_EQ(run(app, {"prog", "-e", "9"}, [] { return 0; }).status, 0);
  EXPECT_EQ(e, 9);
}

TEST(AppCli, CLI11sRangeAndConversionErrorsReadAsTheProgramsOwn) {
  // "--rows: Value 99999 not in range 1 to 1000" and "Could not convert: --n = 1000...": CLI11's words.
  auto error_for = [](const std::vector<std::string>& args) {
    CLI::App app;
    setup_app(app, "prog", false);
    int rows = 1, n = 0;
    double size = 1;
    app.add_option("--rows", rows)->check(CLI::Range(1, 1000));
    app.add_option("--size", size)->check(CLI::Range(0.001, 1000.0));
    app.add_option("--n", n);
    const Outcome r = run(app, args, [] { return 0; });
    EXPECT_EQ(r.status, 2);
    return r.err;
  };
  EXPECT_EQ(error_for({"prog", "--rows", "99999"}), "prog: --rows: expected 1 to 1000, got 99999 (see prog --help)\n");
  EXPECT_EQ(error_for({"prog", "--size", "5000"}), "prog: --size: expected 0.001 to 1000, got 5000 (see prog --help)\n");
  EXPECT_EQ(error_for({"prog", "--n", "100000000000000000000"}),
            "prog: --n: expected a number it can hold, got 100000000000000000000 (see prog --help)\n");
}

TEST(AppCli, ARewrittenFileMustBeARegularOneOrNew) {
  CLI::App app;
  setup_app(app, "prog", false);
  std::string ck;
  app.add_option("--checkpoint", ck)->check(rewritable_file());
  const std::string dir = wh::test::temp_dir("cli_test");
  const std::string fifo = dir + "/ck.fifo";
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  Outcome r = run(app, {"prog", "--checkpoint", fifo}, [] { return 0; });
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--checkpoint: " + fifo + ": is a FIFO: expected a regular file"), std::string::npos) << r.err;
  for (const std::string& bad : {std::string("/dev/null"), std::string("-"), dir}) {
    r = run(app, {"prog", "--checkpoint", bad}, [] { return 0; });
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_NE(r.err.find("expected a regular file"), std::string::npos) << r.err;
  }
  EXPECT_EQ(run(app, {"prog", "--checkpoint", dir + "/new.ck"}, [] { return 0; }).status, 0);
  std::filesystem::remove(fifo);
}

TEST(AppCli, ArgsMapRecordsValuesDefaultsAndFlagsButNoDestinations) {
  CLI::App app;
  setup_app(app, "prog", false);
  io::OutputOptions out;
  add_output_options(app, out);
  int seed = 1;
  double dt = 0.005;
  bool fast = false;
  std::vector<std::string> inputs;
  std::string log;
  app.add_option("--seed", seed);
  app.add_option("--dt", dt);
  app.add_flag("--fast", fast);
  app.add_option("-t,--terrain", inputs);
  app.add_option("--log", log);
  io::Map m;
  const Outcome r = run(app, {"prog", "--seed", "3", "--seed", "5", "-t", "a.mp", "-t", "b.mp", "-o", "x.mp", "--json",
                          "--log", "l.mp"},
                    [&] {
                      m = args_map(app);
                      return 0;
                    });
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(seed, 5);  // a repeated single-value option takes its last value
  EXPECT_EQ(out.output, "x.mp");
  EXPECT_TRUE(out.json);
  const std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  io::Fields f(oh.get(), "args");
  EXPECT_EQ(f.string("seed"), "5");
  EXPECT_EQ(f.string("dt"), "0.005");  // not given: its default
  // A flag given reads as set, one not given as unset (with the installed CLI11 the map holds the flag's text:
  // args_map's boolean branch, for options of type size 0, does not fire).
  EXPECT_TRUE(flag_value(f.get("json")));
  EXPECT_FALSE(flag_value(f.get("fast")));
  const msgpack::object& t = f.get("terrain");
  ASSERT_EQ(t.type, msgpack::type::ARRAY);
  ASSERT_EQ(t.via.array.size, 2u);
  EXPECT_EQ(t.via.array.ptr[1].as<std::string>(), "b.mp");
  EXPECT_FALSE(f.has("output"));  // destinations do not change the bytes written
  EXPECT_FALSE(f.has("log"));
  EXPECT_FALSE(f.has("help"));
  EXPECT_FALSE(f.has("version"));
}

TEST(AppCli, ProducerAndVersionText) {
  const std::string p = producer("rollout");
  EXPECT_EQ(p.rfind("rollout ", 0), 0u);
  EXPECT_GT(p.size(), std::string("rollout ").size());
  const std::string v = version_text("rollout");
  EXPECT_EQ(v.rfind(p + "\ncommit ", 0), 0u) << v;
  EXPECT_NE(v.find("\nbuilt "), std::string::npos) << v;
}

TEST(AppCli, SharePathFindsTerrainsUnderShareAndRobotsAtTheTop) {
  const char* was = std::getenv("WHEELY_SHARE");
  const std::string saved = was ? was : "";
  ::setenv("WHEELY_SHARE", WHEELY_SOURCE_DIR, 1);
  EXPECT_EQ(share_dir(), WHEELY_SOURCE_DIR);
  EXPECT_EQ(share_path("terrains/levels.csv"), std::string(WHEELY_SOURCE_DIR) + "/share/terrains/levels.csv");
  EXPECT_EQ(share_path("robots/wheely.urdf"), std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf");
  EXPECT_EQ(share_path("no/such/file"), std::string(WHEELY_SOURCE_DIR) + "/no/such/file");
  if (was) ::setenv("WHEELY_SHARE", saved.c_str(), 1);
  else ::unsetenv("WHEELY_SHARE");
}

TEST(AppCli, ArgsMapRecordsAShippedDefaultByItsNameInTheDataDirectory) {
  const char* was = std::getenv("WHEELY_SHARE");
  const std::string saved = was ? was : "";
  ::setenv("WHEELY_SHARE", WHEELY_SOURCE_DIR, 1);
  CLI::App app;
  setup_app(app, "prog", false);
  std::string robot = share_path("robots/wheely.urdf"), levels = share_path("terrains/levels.csv"), given;
  app.add_option("--robot", robot)->capture_default_str();
  app.add_option("--levels", levels)->capture_default_str();
  app.add_option("--other", given)->capture_default_str();
  io::Map m;
  const Outcome r = run(app, {"prog", "--other", std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf"}, [&] {
    m = args_map(app);
    return 0;
  });
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string bytes = m.bytes();
  msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size());
  io::Fields f(oh.get(), "args");
  EXPECT_EQ(f.string("robot"), "robots/wheely.urdf");
  EXPECT_EQ(f.string("levels"), "share/terrains/levels.csv");
  // What the user typed stays as typed, an absolute path included.
  EXPECT_EQ(f.string("other"), std::string(WHEELY_SOURCE_DIR) + "/robots/wheely.urdf");
  if (was) ::setenv("WHEELY_SHARE", saved.c_str(), 1);
  else ::unsetenv("WHEELY_SHARE");
}
