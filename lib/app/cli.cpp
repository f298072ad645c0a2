// The programs' shared command-line conventions: help and version, exit statuses, finding share/ data.
#include "app/cli.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <regex>
#include <sstream>

#include "core/error.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"
#include "io/bad_value.hpp"
#include "io/toml.hpp"
#include "wheely_build_info.hpp"

namespace wh::app {

std::string producer(const std::string& program) { return program + " " + WHEELY_VERSION; }

std::string version_text(const std::string& program) {
  return producer(program) + "\ncommit " + WHEELY_COMMIT + "\nbuilt " + WHEELY_BUILD_FLAGS;
}

namespace {
// CLI11's help, with a boolean option's default as it is given on the command line: BOOLEAN=true, not the
// BOOLEAN=1 its default captures (1 is refused).
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* opt) const override {
    std::string text = CLI::Formatter::make_option_opts(opt);
    const std::string type = opt->get_type_name();
    const std::string value = opt->get_default_str();
    if (type.rfind("BOOLEAN", 0) != 0 || (value != "1" && value != "0")) return text;
    const std::string written = get_label(type) + "=" + value;
    const size_t at = text.find(written);
    if (at != std::string::npos)
      text.replace(at, written.size(), get_label(type) + (value == "1" ? "=true" : "=false"));
    return text;
  }
};
}  // namespace

namespace {
// CLI11's TOML reader, refusing a key that names no option of the program (CLI11 ignored it: a misspelt "gama"
// left the run at its default gamma), with the file and line.
class KnownKeysToml : public CLI::ConfigTOML {
 public:
  explicit KnownKeysToml(const CLI::App& app) : app_(app) {}
  // The file's items, or ConfigError naming the first key that no option takes.
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    const std::string text(std::istreambuf_iterator<char>(input), {});
    std::istringstream copy(text);
    std::vector<CLI::ConfigItem> given = CLI::ConfigTOML::from_config(copy);
    for (const CLI::ConfigItem& item : given) {
      if (item.name == "++" || item.name == "--" || known(item)) continue;  // "++", "--": a section's bounds
      const CLI::Option* config = app_.get_config_ptr();
      const std::string file = config && !config->results().empty() ? config->results().back() : "the --config file";
      throw CLI::ConfigError(file + line_of(text, item.fullname()) + ": unknown key '" + shown(item.fullname()) + "'");
    }
    return given;
  }

 private:
  // Whether CLI11 gives the item to an option: the lookup of App::_parse_single_config, sections none's.
  bool known(const CLI::ConfigItem& item) const {
    if (!item.parents.empty()) return false;
    const std::string& key = item.name;
    return app_.get_option_no_throw("--" + key) || (key.size() == 1 && app_.get_option_no_throw("-" + key)) ||
           app_.get_option_no_throw(key);
  }
  // ": line N" where the key is set, or "" where the robot files' reader does not follow the text.
  static std::string line_of(const std::string& text, const std::string& fullname) {
    try {
      for (const io::TomlItem& t : io::parse_toml(text, "config"))
        if (t.fullname() == fullname) return ": line " + std::to_string(t.line);
    } catch (const Error&) {
    }
    return "";
  }
  const CLI::App& app_;
};
}  // namespace

void setup_app(CLI::App& app, const std::string& program, bool with_config) {
  app.name(program);
  app.formatter(std::make_shared<HelpFormatter>());
  app.set_version_flag("--version", version_text(program));
  if (with_config) {
    app.set_config("--config", "", "Read settings from a TOML file (flags given on the command line win)");
    app.config_formatter(std::make_shared<KnownKeysToml>(app));
  }
  app.option_defaults()->always_capture_default();
}

CLI::Validator finite_range(double lo, double hi) {
  const CLI::Range range(lo, hi);
  return CLI::Validator(
      [lo, hi](std::string& value) -> std::string {
        double x = 0;
        if (!parse_finite(value, x)) return "expected a finite number, got '" + shown(value) + "'";
        if (x < lo || x > hi) {
          return "expected " + number_text(lo) + " to " + number_text(hi) + ", got " + shown(value);
        }
        return "";
      },
      range.get_description(), range.get_name());
}

CLI::Validator whole_range(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& value) -> std::string {
        long long n = 0;
        size_t used = 0;
        try {
          n = std::stoll(value, &used, 10);
        } catch (const std::exception&) {
          used = 0;
        }
        const std::string bounds = "expected " + std::to_string(lo) + " to " + std::to_string(hi);
        if (used == 0 || used != value.size()) return bounds + ", got '" + shown(value) + "'";
        if (n < lo || n > hi) return bounds + ", got " + value;
        return "";
      },
      "INT in [" + std::to_string(lo) + " - " + std::to_string(hi) + "]");
}

CLI::Validator rewritable_file() {
  return CLI::Validator([](std::string& value) -> std::string {
    const std::string why = ": expected a regular file (rewritten in place, read back by --resume)";
    if (value.empty() || value == "-") return "'" + value + "'" + why;
    struct stat st;
    if (::stat(value.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return "";  // a new file, or one to replace
    const char* kind = S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode) ? "a character device"
                       : S_ISDIR(st.st_mode) ? "a directory"
                       : S_ISBLK(st.st_mode) ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a regular file";
    return value + ": is " + kind + why;
  }, "");
}

CLI::Validator thread_count() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        long long n = 0;
        size_t used = 0;
        try {
          n = std::stoll(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != value.size()) return "expected a whole number of threads, got '" + value + "'";
        if (n < 0 || n > kMaxThreads)
          return value + " threads: expected 0 (every core) to " + std::to_string(kMaxThreads) +
                 " (more threads than cores only wait)";
        return "";
      },
      "0.." + std::to_string(kMaxThreads));
}

void add_output_options(CLI::App& app, io::OutputOptions& out) {
  app.add_option("-o,--output", out.output, "Output file (written atomically), or - for stdout")->capture_default_str();
  app.add_flag("--json", out.json, "Write JSON Lines instead of msgpack");
}

namespace {
// Options that only say where outputs go: the bytes written do not depend on them, so headers leave them out
// (the same run written to two names gives the same bytes).
bool names_a_destination(const std::string& name) {
  return name == "output" || name == "log" || name == "checkpoint" || name == "preview" || name == "plot" ||
         name == "export";
}
}  // namespace

namespace {
// A default that is a shipped file (share_path) as its name inside the data directory, e.g. robots/wheely.urdf:
// what a user would type from the source tree, not the absolute path of the machine the file was made on.
std::string data_relative(const std::string& value) {
  const std::string base = share_dir();
  if (base.empty() || value.size() <= base.size() + 1 || value.compare(0, base.size(), base) != 0 ||
      value[base.size()] != '/')
    return value;
  return value.substr(base.size() + 1);
}
}  // namespace

io::Map args_map(const CLI::App& app) {
  io::Map m;
  for (const CLI::Option* opt : app.get_options()) {
    std::string name = opt->get_single_name();
    if (name.empty() || name == "help" || name == "version" || name == "help-all") continue;
    if (names_a_destination(name)) continue;
    std::vector<std::string> res = opt->results();
    if (res.empty() && opt->get_group() == kGivenOnlyGroup) continue;
    if (res.empty()) {
      std::string def = opt->get_default_str();
      if (opt->get_type_size() == 0) {
        m.put(name, false);
        continue;
      }
      m.put(name, data_relative(def));
      continue;
    }
    if (opt->get_type_size() == 0) {
      m.put(name, true);
    } else if (opt->get_expected_max() <= 1) {
      m.put(name, res.back());  // a repeated single-value option took its last value
    } else {
      m.put(name, res);
    }
  }
  return m;
}

namespace {
// A single-value option given twice takes its last value, as GNU tools do (CLI11 refuses it by default).
void take_last_values(CLI::App& app) {
  for (CLI::Option* opt : app.get_options())
    if (opt->get_type_size() != 0 && opt->get_expected_max() <= 1)
      opt->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) take_last_values(*sub);
}
}  // namespace

namespace {
// Whether this command line (or one of its subcommands) has the option --name.
bool has_flag(const CLI::App& app, const std::string& name) {
  if (app.get_option_no_throw("--" + name)) return true;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (has_flag(*sub, name)) return true;
  return false;
}
}  // namespace

std::string flag_for(const CLI::App& app, const std::string& key) { return has_flag(app, key) ? "--" + key : key; }

namespace {
// Whether a command-line value names a file or a place for one (it or its directory exists): a message must name
// the file whole, however long its path.
bool names_a_path(const std::string& value) {
  std::error_code ec;
  const std::filesystem::path p(value);
  return std::filesystem::exists(p, ec) || (p.has_parent_path() && std::filesystem::is_directory(p.parent_path(), ec));
}

// The message with every command-line value longer than kShownChars (a path aside) cut as shown() cuts it:
// CLI11's words and the library's echo a value whole, and a 100 kB argument would bury the line's point.
std::string shorten_arguments(std::string message, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string value = argv[i];
    const size_t eq = value.find('=');
    if (value.rfind("--", 0) == 0 && eq != std::string::npos) value.erase(0, eq + 1);
    if (value.size() <= kShownChars || names_a_path(value)) continue;
    const std::string cut = shown(value);
    for (size_t at = message.find(value); at != std::string::npos; at = message.find(value, at + cut.size()))
      message.replace(at, value.size(), cut);
  }
  return message;
}
}  // namespace

namespace {
// The problem with a whole number as written ("" when there is none), rewritten to plain decimal: CLI11 reads
// "010" as octal 8 and "0x10" as hex, and an unsigned option took "-1" or 1e20's digits as 2^64 - 1.
std::string whole_number_problem(std::string& value, bool is_unsigned) {
  const std::string given = value;
  std::string digits = value;
  std::string sign;
  if (!digits.empty() && (digits[0] == '+' || (digits[0] == '-' && !is_unsigned))) {
    if (digits[0] == '-') sign = "-";
    digits.erase(0, 1);
  }
  const bool plain = !digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos;
  const std::string expected = is_unsigned ? "expected a whole number 0 to 18446744073709551615" : "expected a whole number";
  if (!plain) return expected + ", got '" + shown(given) + "'";
  digits.erase(0, std::min(digits.find_first_not_of('0'), digits.size() - 1));
  if (is_unsigned && (digits.size() > 20 || (digits.size() == 20 && digits > "18446744073709551615")))
    return expected + ", got " + shown(given);
  value = sign + digits;
  return "";
}

// One check for every option that takes a value, whatever its program: no empty value (CLI11 took "" as 0 or as
// the default), booleans only true or false (it took 2, yes, on), whole numbers in plain decimal with no wrap,
// and no NaN or infinity for a number (CLI11's Range, and options without one, let them through).
void check_values_strictly(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) {
    if (opt->get_expected_max() == 0) {
      // A flag given a value (--json=2, a TOML key = 2 or "yes"): CLI11 took any number, and -1, 0 and no as false.
      opt->transform(CLI::Validator(
          [](std::string& value) -> std::string {
            if (value == "true" || value == "false") return "";
            return "expected true or false (or no value), got '" + shown(value) + "'";
          },
          ""));
      continue;
    }
    const std::string full = opt->get_type_name();  // "INT" or "INT:" and its validators' descriptions
    const std::string type = full.substr(0, full.find(':'));
    opt->transform(CLI::Validator(
        [type](std::string& value) -> std::string {
          if (value.empty()) return "expected a value, got an empty string";
          if (type == "BOOLEAN" && value != "true" && value != "false")
            return "expected true or false, got '" + shown(value) + "'";
          if (type == "INT" || type == "UINT") return whole_number_problem(value, type == "UINT");
          double x = 0;
          if (type == "FLOAT" && !parse_finite(value, x)) return "expected a finite number, got '" + shown(value) + "'";
          return "";
        },
        ""));
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) check_values_strictly(*sub);
}
}  // namespace

namespace {
// A bound as CLI11's Range prints it (std::to_string: "0.001000") as the programs write numbers ("0.001").
std::string bound_text(const std::string& printed) {
  char* end = nullptr;
  const double v = std::strtod(printed.c_str(), &end);
  return end && *end == '\0' && end != printed.c_str() ? number_text(v) : printed;
}

// CLI11's words for a number past its range or its type, as the programs' own say it: "--rows: Value 99999 not in
// range 1 to 1000" as "--rows: expected 1 to 1000, got 99999", "Could not convert: --n = 1e30's digits" as
// "--n: expected a number it can hold, got ...". Other messages as they are.
std::string in_our_words(const std::string& message) {
  static const std::regex range("^(.+): Value (.*) not in range (\\S+) to (\\S+)$");
  static const std::regex conversion("^Could not convert: (\\S+) = (.*)$");
  std::smatch m;
  if (std::regex_match(message, m, range))
    return m[1].str() + ": expected " + bound_text(m[3].str()) + " to " + bound_text(m[4].str()) + ", got " + m[2].str();
  if (std::regex_match(message, m, conversion))
    return m[1].str() + ": expected a number it can hold, got " + m[2].str();
  return message;
}
}  // namespace

int run_main(CLI::App& app, const std::string& program, int argc, char** argv, const std::function<int()>& body) {
  take_last_values(app);
  check_values_strictly(app);
  // One line on stderr, "PROGRAM: MESSAGE", with long arguments cut; returns the exit status.
  auto fail = [&](int status, const std::string& message) {
    const std::string m = shorten_arguments(message, argc, argv);
    std::fprintf(stderr, "%s: %s\n", program.c_str(), m.c_str());
    return status;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(2, in_our_words(e.what()) + " (see " + program + " --help)");
  }
  try {
    return body();
  } catch (const BrokenPipe&) {
    // Behave like any filter whose reader went away: die of SIGPIPE, silently.
    std::fflush(stderr);
    std::signal(SIGPIPE, SIG_DFL);
    std::raise(SIGPIPE);
    return 141;
  } catch (const Stopped& e) {
    // A signal ended a wait on a FIFO's reader: as a run stopped by it, saying what was not written.
    return fail(128 + e.signal, "stopped by signal " + std::to_string(e.signal) + ": " + e.what());
  } catch (const BadValue& e) {
    // The library names settings by key; on this command line they are flags.
    return fail(2, e.render([&app](const std::string& key) { return flag_for(app, key); }));
  } catch (const UsageError& e) {
    return fail(2, e.what());
  } catch (const Error& e) {
    return fail(1, e.what());
  } catch (const std::bad_alloc&) {
    return fail(1, "out of memory");
  } catch (const std::exception& e) {
    return fail(1, e.what());
  }
}

namespace {
std::filesystem::path self_dir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : p.parent_path();
}
}  // namespace

std::string share_dir() {
  if (const char* env = std::getenv("WHEELY_SHARE"); env && *env) return env;
  std::error_code ec;
  std::filesystem::path installed = self_dir() / WHEELY_SHARE_RELATIVE;
  if (std::filesystem::exists(installed / "terrains", ec)) return std::filesystem::weakly_canonical(installed, ec).string();
  return std::string(WHEELY_SOURCE_DIR);
}

std::string share_path(const std::string& relative) {
  std::filesystem::path base = share_dir();
  // In the source tree terrains live under share/ and robots at the top; installed, both sit in share/wheely/.
  std::error_code ec;
  if (std::filesystem::exists(base / relative, ec)) return (base / relative).string();
  if (std::filesystem::exists(base / "share" / relative, ec)) return (base / "share" / relative).string();
  return (base / relative).string();
}

}  // namespace wh::app
