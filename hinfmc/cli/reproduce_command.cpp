// hinfmc reproduce: the paper's Tables 1 and 2 reproduced (study/reproduction_study.hpp),
// each campaign's report, and the reproduction report.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/engine/mpi_context.hpp"
#include "hinfmc/reports/reproduction_report.hpp"
#include "hinfmc/study/reproduction_study.hpp"

namespace hinfmc::cli {

namespace {

namespace fs = std::filesystem;

struct ReproduceOptions {
  std::string out_dir;
  std::string trials_text = "200";
  std::string seed_text = "1";
  std::string threads_text;
  bool resume = false;
};

void run_reproduce(const ReproduceOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  study::ReproductionOptions options;
  options.out_dir = o.out_dir;
  options.resume = o.resume;
  options.trials = parse_integer(o.trials_text, "--trials", 2, 1000000);
  options.seed = parse_seed(o.seed_text, "--seed");
  if (!o.threads_text.empty())
    options.threads = static_cast<int>(parse_integer(o.threads_text, "--threads", 1, 1024));
  if (o.out_dir.empty()) throw study::InputError("--out: expected a directory path");
  study::require_own_output_directory(o.out_dir, "--out", study::OwnedOutput::Reproduction);
  vocabulary::ReproductionInput input = naming_flags(
      {"out", "trials", "threads", "resume"}, [&] { return study::run_reproduction(options); });
  // Under mpirun every rank ran the campaigns; rank 0 alone writes the reports.
  if (study::MpiContext::instance().rank() != 0) return;
  const fs::path out(o.out_dir);
  // Each campaign's summary was computed (and written) by run_reproduction.
  write_campaign_report((out / study::kFaithfulDir).string(), &input.faithful.summary,
                        options.threads);
  write_campaign_report((out / study::kRigorousDir).string(), &input.rigorous.summary,
                        options.threads);
  input.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  reports::write_reproduction(input, out.string());
  std::cout << "reproduce: " << options.trials << " trials per scenario in " << input.seconds
            << " s; " << (out / "reproduction.html").string() << " (and reproduction.md; "
            << "campaigns in " << study::kFaithfulDir << "/ and " << study::kRigorousDir << "/)\n";
}

}  // namespace

void add_reproduce(CLI::App& app) {
  auto o = std::make_shared<ReproduceOptions>();
  CLI::App* sub = app.add_subcommand(
      "reproduce", "Reproduce the paper's Tables 1 and 2 (paper-faithful and rigorous settings)");
  sub->add_option("--out", o->out_dir, "Output directory")->required();
  sub->add_option("--trials", o->trials_text, "Monte Carlo trials per scenario (default 200)");
  sub->add_option("--seed", o->seed_text, "Campaign seed (default 1)");
  sub->add_option("--threads", o->threads_text,
                  "OpenMP threads, and the reports' gnuplot processes (default: all cores)");
  sub->add_flag("--resume", o->resume,
                "Continue an interrupted reproduction in DIR (same --trials and --seed)");
  sub->callback([o] { run_reproduce(*o); });
}

}  // namespace hinfmc::cli
