// hinfmc run / export / merge: the campaign engine's command line.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "study/argument_parsing.hpp"
#include "study/campaign_report_input.hpp"
#include "study/campaign_runner.hpp"
#include "study/campaign_summary.hpp"
#include "study/commands.hpp"
#include "study/config.hpp"
#include "study/errors.hpp"
#include "study/export_rows.hpp"
#include "study/mpi_context.hpp"
#include "study/output.hpp"
#include "study/result_store.hpp"

namespace hinfmc::study {

namespace {

namespace fs = std::filesystem;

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
  options.quiet = o.quiet;
  if (!o.threads_text.empty())
    options.threads = static_cast<int>(parse_integer(o.threads_text, "--threads", 1, 1024));
  if (!o.shard_text.empty()) options.shard = parse_shard(o.shard_text);

  const RunOutcome outcome = run_campaign(config, options);
  const MpiContext& mpi = MpiContext::instance();
  if (mpi.rank() != 0) return;
  const OrderedJson summary = write_summary(o.out_dir);
  if (outcome == RunOutcome::Interrupted) {
    std::cerr << "hinfmc: interrupted; " << summary["campaign"]["trials_stored"].get<std::int64_t>()
              << " trials are committed in " << o.out_dir
              << "/results.sqlite; continue with --resume\n";
    throw Interrupted();
  }
  write_report(o.out_dir);
  if (!o.quiet) std::cout << format_tables(summary);
  std::cout << "campaign " << config.campaign.name << ": "
            << summary["campaign"]["trials_stored"].get<std::int64_t>() << " trials in "
            << o.out_dir << "/results.sqlite; summary in " << o.out_dir
            << "/summary.json; report in " << o.out_dir << "/report.html\n";
}

struct ExportOptions {
  std::string dir;
  std::string csv_path;
};

void run_export(const ExportOptions& o) {
  auto db = open_results_read_only(results_database_path(o.dir));
  require_writable_file(o.csv_path, "--csv");
  write_file_atomically(o.csv_path, to_csv(read_export_rows(*db)), "--csv");
}

struct MergeOptions {
  std::string out_dir;
  std::vector<std::string> inputs;
};

void run_merge(const MergeOptions& o) {
  if (o.inputs.size() < 1) throw InputError("merge: expected at least one shard directory");
  std::vector<CampaignRecord> shards;
  for (const std::string& dir : o.inputs) {
    auto db = open_results_read_only(results_database_path(dir));
    shards.push_back(read_campaign(*db));
  }
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    if (shards[i].config_json != shards[0].config_json)
      throw InputError(o.inputs[i] + ": its campaign configuration differs from " + o.inputs[0] +
                       "'s; only shards of one campaign can be merged");
    if (shards[i].finished_at.empty())
      throw InputError(o.inputs[i] + ": the shard is unfinished; complete it with --resume first");
    for (const auto& [first, end] : ranges)
      if (shards[i].first_trial < end && first < shards[i].end_trial)
        throw InputError(o.inputs[i] + ": its trials overlap another shard's");
    ranges.emplace_back(shards[i].first_trial, shards[i].end_trial);
  }
  std::error_code error;
  fs::create_directories(o.out_dir, error);
  if (error || !fs::is_directory(o.out_dir))
    throw InputError("--out " + o.out_dir + ": cannot create the directory");
  const std::string path = results_database_path(o.out_dir);
  CampaignRecord merged = shards[0];
  merged.shard_index = 0;
  merged.shard_count = 1;
  for (const CampaignRecord& c : shards) {
    merged.first_trial = std::min(merged.first_trial, c.first_trial);
    merged.end_trial = std::max(merged.end_trial, c.end_trial);
    merged.started_at = std::min(merged.started_at, c.started_at);
  }
  std::string finished = shards[0].finished_at;
  for (const CampaignRecord& c : shards) finished = std::max(finished, c.finished_at);
  ResultStore store = ResultStore::create(path, merged);
  Database& db = store.database();
  try {
    for (const std::string& dir : o.inputs) {
      Statement attach(db, "ATTACH DATABASE ? AS shard");
      attach.bind(1, results_database_path(dir));
      attach.step();
      db.exec(
          "BEGIN; INSERT INTO trials SELECT * FROM shard.trials; "
          "INSERT INTO metrics SELECT * FROM shard.metrics; "
          "INSERT INTO series SELECT * FROM shard.series; COMMIT;");
      db.exec("DETACH DATABASE shard");
    }
    store.set_finished(finished);
  } catch (...) {
    fs::remove(path);
    throw;
  }
  write_summary(o.out_dir);
  write_report(o.out_dir);
  std::cout << "merged " << o.inputs.size() << " shards (trials " << merged.first_trial << ".."
            << merged.end_trial - 1 << ") into " << path << '\n';
}

}  // namespace

void add_run(CLI::App& app) {
  auto o = std::make_shared<RunCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run (or resume) a seeded Monte Carlo campaign into DIR/results.sqlite");
  sub->add_option("campaign", o->campaign_path,
                  "Campaign file (TOML); default: the built-in paper campaign");
  sub->add_option("--out", o->out_dir, "Output directory")->required();
  sub->add_option("--threads", o->threads_text, "OpenMP threads (default: all cores)");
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

}  // namespace hinfmc::study
