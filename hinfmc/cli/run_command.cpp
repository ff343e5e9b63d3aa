// hinfmc run / export / merge: the campaign engine's command line.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/cli/summary_tables.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/engine/mpi_context.hpp"
#include "hinfmc/store/result_database.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/store/shard_merge.hpp"
#include "hinfmc/store/summarize.hpp"
#include "hinfmc/study/campaign_runner.hpp"
#include "hinfmc/vocabulary/trial_rows.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

struct RunCommandOptions {
  std::string campaign_path;
  std::string out_dir;
  std::string threads_text;
  std::string trials_text;
  std::string shard_text;
  bool resume = false;
  bool quiet = false;
};

void run_run(const RunCommandOptions& o) {
  Config config = o.campaign_path.empty() ? default_config() : load_config(o.campaign_path);
  if (!o.trials_text.empty())
    config.campaign.trials = parse_integer(o.trials_text, "--trials", 1, kMaxTrials);
  RunOptions options;
  options.out_dir = o.out_dir;
  options.resume = o.resume;
  // The live progress line on stderr: done/total, trials per second, ETA (a terminal only).
  const bool show_progress =
      !o.quiet && ::isatty(STDERR_FILENO) && MpiContext::instance().rank() == 0;
  if (show_progress)
    options.on_progress = [](const CampaignProgress& p) {
      const double rate = p.seconds > 0 ? (p.done - p.done_at_start) / p.seconds : 0;
      const double eta = rate > 0 ? (p.total - p.done) / rate : 0;
      std::fprintf(stderr, "\r  %lld/%lld trials  %.1f trials/s  ETA %.0f s   ",
                   static_cast<long long>(p.done), static_cast<long long>(p.total), rate, eta);
      std::fflush(stderr);
    };
  if (!o.threads_text.empty())
    options.threads = static_cast<int>(parse_integer(o.threads_text, "--threads", 1, 1024));
  if (!o.shard_text.empty()) {
    try {
      options.shard = parse_shard(o.shard_text);
    } catch (const InvalidSetting& error) {
      throw InputError(error.for_origin("--shard"));
    }
  }

  require_own_output_directory(o.out_dir, "--out", OwnedOutput::Campaign);
  // The report needs DIR/fig as a directory: refused now rather than after the trials ran.
  require_figure_directory(o.out_dir, "--out");
  const CampaignRunSummary run = [&] {
    try {
      return naming_flags({"out", "threads", "shard", "resume"},
                          [&] { return run_campaign(config, options); });
    } catch (...) {
      if (show_progress) std::fprintf(stderr, "\n");
      throw;
    }
  }();
  if (show_progress) std::fprintf(stderr, "\n");
  const MpiContext& mpi = MpiContext::instance();
  if (run.outcome == RunOutcome::Interrupted) {
    // The message first: under mpirun the ranks are killed about a second after SIGTERM.
    if (mpi.rank() == 0) {
      std::cerr << "hinfmc: interrupted; " << run.trials_committed << " trials are committed in "
                << o.out_dir << "/results.sqlite; continue with: hinfmc run "
                << (o.campaign_path.empty() ? "" : shell_word(o.campaign_path) + " ") << "--out "
                << shell_word(o.out_dir)
                << (o.trials_text.empty() ? "" : " --trials " + shell_word(o.trials_text))
                << (o.shard_text.empty() ? "" : " --shard " + shell_word(o.shard_text))
                << " --resume\n";
      write_summary(o.out_dir, ResultReader::Integrity::WrittenHere);
    }
    throw Interrupted();
  }
  if (mpi.rank() != 0) return;
  const vocabulary::CampaignSummary summary =
      write_summary(o.out_dir, ResultReader::Integrity::WrittenHere);
  write_campaign_report(o.out_dir, &summary, options.threads);
  if (!o.quiet) std::cout << format_tables(summary) << "engine: " << run.BriefReport() << "\n";
  std::cout << "campaign " << config.campaign.name << ": " << summary.campaign.trials_stored
            << " trials in " << o.out_dir << "/results.sqlite; summary in " << o.out_dir
            << "/summary.json; report in " << o.out_dir << "/report.html\n";
}

struct ExportOptions {
  std::string dir;
  std::string csv_path;
};

void run_export(const ExportOptions& o) {
  const ResultReader results = ResultReader::open_directory(o.dir);
  // The campaign row is read (and checked) even though the CSV does not show it: an export
  // of a database whose campaign row is damaged or edited would pass it on as valid.
  // An unfinished campaign (running, or stopped before its end) is refused: its rows are a
  // fragment that would pass for the campaign. A finished shard records finished_at too.
  if (results.campaign().finished_at.empty())
    throw InputError(o.dir + ": unfinished campaign (no finished_at): run --resume first");
  require_writable_file(o.csv_path, "--csv", {results_database_path(o.dir)});
  write_file_atomically(o.csv_path, vocabulary::to_csv(results.export_rows()), "--csv");
}

struct MergeOptions {
  std::string out_dir;
  std::vector<std::string> inputs;
};

void run_merge(const MergeOptions& o) {
  const MergeSummary merged = naming_flags({"out"}, [&] {
    require_own_output_directory(o.out_dir, "--out", OwnedOutput::Campaign);
    return merge_shards(o.inputs, o.out_dir);
  });
  const vocabulary::CampaignSummary summary =
      write_summary(o.out_dir, ResultReader::Integrity::WrittenHere);
  write_campaign_report(o.out_dir, &summary);
  std::cout << "merged " << merged.shards << " shards (trials " << merged.first_trial << ".."
            << merged.end_trial - 1 << ") into " << merged.database << '\n';
}

}  // namespace

void add_run(CLI::App& app) {
  auto o = std::make_shared<RunCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run (or resume) a seeded Monte Carlo campaign into DIR/results.sqlite");
  sub->add_option("campaign", o->campaign_path,
                  "Campaign file (TOML); default: the built-in paper campaign");
  sub->add_option("--out", o->out_dir, "Output directory")->required();
  sub->add_option("--threads", o->threads_text,
                  "OpenMP threads, and the report's gnuplot processes (default: all cores)");
  sub->add_option("--trials", o->trials_text, "Number of trials (overrides the file)");
  sub->add_option("--shard", o->shard_text,
                  "Run trial range i of N (i/N, 0-based), for job arrays");
  sub->add_flag("--resume", o->resume, "Continue a killed campaign in DIR");
  sub->add_flag("--quiet", o->quiet, "No progress line and no tables");
  sub->callback([o] { run_run(*o); });
}

void add_export(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export", "Write every per-trial metric row of a campaign as CSV (17 digits, no timings)");
  sub->add_option("dir", o->dir, "Campaign directory")->required();
  sub->add_option("--csv", o->csv_path, "Output CSV file")->required();
  sub->callback([o] { run_export(*o); });
}

void add_merge(CLI::App& app) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* sub = app.add_subcommand("merge", "Merge finished shard databases of one campaign");
  sub->add_option("--out", o->out_dir, "Output directory")->required();
  sub->add_option("shards", o->inputs, "Shard directories")->required();
  sub->callback([o] { run_merge(*o); });
}

}  // namespace hinfmc::cli
