// selector-fit: fit the terrain selector (a wheely.selector file) on rollout's history windows.
#include "app/cli.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "io/output_file.hpp"
#include "nn/mlp.hpp"
#include "selector/fit.hpp"

int main(int argc, char** argv) {
  const std::string program = "selector-fit";
  // Layer widths as a selector file may hold them (nn::read_sizes), and a window's most rows (60 s, --rate 0.001).
  constexpr long long kMaxWidth = 65536, kMaxRows = 60000;
  CLI::App app{"Fit the blind terrain selector on history windows (rollout --history-every): an MLP over the "
               "subsampled window and a 1-D convolution over time, split by episode, early-stopped on validation; "
               "the better one is written as a wheely.selector file and both are reported."};
  wh::app::setup_app(app, program, true);

  std::vector<std::string> inputs{"-"}, tests, models{"mlp", "conv"};
  std::string output;
  double rate = 0.1;
  int threads = 1;
  bool json = false;
  wh::selector::FitOptions o;
  app.add_option("inputs", inputs, "Rollout streams with history records (files, or - for stdin)")->capture_default_str();
  app.add_option("-o,--output", output, "Selector file to write (wheely.selector), atomically")->required();
  app.add_option("--test", tests, "Held-out rollout streams (terrains of seeds training never saw): the report's windows "
                                  "(default: the validation episodes)");
  app.add_flag("--json", json, "The report as one JSON line instead of text");
  app.add_option("--rate", rate, "Seconds between the window rows the selector sees")
      ->check(wh::app::finite_range(0.001, wh::kMaxHistorySeconds))
      ->capture_default_str();
  app.add_option("--model", models, "Candidate networks (mlp, conv): the better on validation is kept")
      ->delimiter(',')->allow_extra_args(false)->capture_default_str();
  app.add_option("--validation", o.validation, "Fraction of the episodes held out for early stopping")->capture_default_str();
  app.add_option("--epochs", o.epochs, "Most passes over the training windows")
      ->check(wh::app::whole_range(1, 1000000))->capture_default_str();
  app.add_option("--patience", o.patience, "Stop after this many epochs without a better validation")
      ->check(wh::app::whole_range(1, 1000000))->capture_default_str();
  app.add_option("--batch", o.batch, "Windows per Adam step")->check(wh::app::whole_range(1, 1 << 20))->capture_default_str();
  app.add_option("--learning-rate", o.learning_rate, "Adam's learning rate")
      ->check(wh::app::finite_range(1e-9, 1.0))->capture_default_str();
  app.add_option("--seed", o.seed, "Seed of the split, the shuffles and the initial weights")->capture_default_str();
  app.add_option("--threads", threads, "Threads for the matrix products (the output depends on it)")
      ->check(wh::app::whole_range(1, wh::kMaxThreads))->capture_default_str();
  app.add_option("--mlp-hidden", o.mlp_hidden, "Hidden layers of the MLP candidate")
      ->delimiter(',')->allow_extra_args(false)->check(wh::app::whole_range(1, kMaxWidth))->capture_default_str();
  app.add_option("--conv-channels", o.conv_channels, "Channels of the convolution")
      ->check(wh::app::whole_range(1, kMaxWidth))->capture_default_str();
  app.add_option("--conv-kernel", o.conv_kernel, "Kernel of the convolution, in window rows")
      ->check(wh::app::whole_range(1, kMaxRows))->capture_default_str();
  app.add_option("--conv-stride", o.conv_stride, "Stride of the convolution, in window rows")
      ->check(wh::app::whole_range(1, kMaxRows))->capture_default_str();
  app.add_option("--conv-hidden", o.conv_hidden, "Hidden layers of the convolution's head")
      ->delimiter(',')->allow_extra_args(false)->check(wh::app::whole_range(1, kMaxWidth))->capture_default_str();
  app.add_flag("--no-balance", [&](std::int64_t given) { o.balance = given <= 0; },  // --no-balance=false: -1
               "Do not weight the classes by inverse frequency");
  app.add_flag("-q,--quiet", o.quiet, "No progress lines on stderr");

  return wh::app::run_main(app, program, argc, argv, [&] {
    o.models.clear();
    for (const std::string& m : models) o.models.push_back(wh::selector::parse_arch(m, "--model"));
    wh::nn::set_threads(threads);
    const wh::selector::WindowSet data = wh::selector::read_histories(inputs, rate);
    std::optional<wh::selector::WindowSet> test;
    if (!tests.empty()) test = wh::selector::read_histories(tests, rate);
    if (test && test->size() == 0) {
      std::string names;
      for (const std::string& t : tests) names += (names.empty() ? "" : ", ") + (t == "-" ? std::string("<stdin>") : t);
      throw wh::Error(names + ": no history windows to test on (write them with rollout --history-every)");
    }
    wh::selector::FitResult r = wh::selector::fit_selector(data, test ? &*test : nullptr, o);
    r.selector.training = wh::selector::training_map(r, inputs, tests, o);
    wh::selector::write_selector(output, r.selector, wh::app::producer(program), wh::app::args_map(app));
    const std::string report = json ? wh::selector::report_json(r) : wh::selector::report_text(r);
    // Through the stream library, as every program writes stdout: a full disk or a closed pipe is reported.
    wh::io::write_file("-", report);
    return 0;
  });
}
