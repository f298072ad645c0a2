// The conventions every program's command line follows: --help and --version, values taken as written, exit 2 for
// usage and 1 for runtime errors, quiet on a closed pipe; the args a header records; where share/ data is.
#pragma once
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "io/output_options.hpp"
#include "io/record.hpp"
#include "io/stream.hpp"

namespace wh::app {

// Create an App with the program's description, --version and a TOML --config (when with_config).
void setup_app(CLI::App& app, const std::string& program, bool with_config);
// --threads N: 0 (every core) to kMaxThreads; above it, refused with the cap and the reason.
CLI::Validator thread_count();
// CLI::Range(lo, hi) that also refuses NaN and the infinities, which compare false with any bound and so pass it.
CLI::Validator finite_range(double lo, double hi);
// A whole number from lo to hi, with finite_range's words ("expected 1 to 256, got 0").
CLI::Validator whole_range(long long lo, long long hi);
// A file that is rewritten in place and read back later (ppo-train's --checkpoint): a regular file or a new path.
// A FIFO blocked the second write for ever (its reader had gone), and a device or stdout keeps nothing to resume.
CLI::Validator rewritable_file();
// Add -o/--output and --json (the output flags every stream-writing program shares).
void add_output_options(CLI::App& app, io::OutputOptions& out);
// The option group whose options the headers' args record only when given: settings added after files recorded
// every option at its default (the perturbations of lib/task/settings), so that files written without them keep
// their bytes.
inline constexpr const char* kGivenOnlyGroup = "Perturbations";
// The arguments the program ran with, as a map for stream headers (option name -> value or list), less the
// options that only name a destination (-o, --log, --checkpoint, --preview, --plot, --export) and those of
// kGivenOnlyGroup not given. A default that is a shipped file is recorded by its name in the data directory
// (robots/wheely.urdf), not by this machine's absolute path.
io::Map args_map(const CLI::App& app);
// "program 0.1.0": what stream headers record.
std::string producer(const std::string& program);
// What --version prints: the producer line, then the commit and the build type, compiler and flags.
std::string version_text(const std::string& program);

// The flag that gives setting `key` on app's command line ("--spawn"), or the bare key where app has none.
std::string flag_for(const CLI::App& app, const std::string& key);
// Parse argv, run body, map exceptions to one-line errors and exit statuses (a wh::BadValue names its settings as
// this program's flags; wh::Stopped exits 128 + its signal). Returns the exit status.
int run_main(CLI::App& app, const std::string& program, int argc, char** argv, const std::function<int()>& body);

// Where share/ data lives: $WHEELY_SHARE, then next to the installed binary, then the source tree.
std::string share_dir();
// A file under share/ (e.g. "terrains/levels.csv") or under the robots directory ("robots/wheely.urdf").
std::string share_path(const std::string& relative);

}  // namespace wh::app
