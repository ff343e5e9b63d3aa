// hinfmc report: the campaign report from the database alone; also run at the end of
// `hinfmc run`, `merge` and `reproduce`.
#include <unistd.h>

#include <iostream>
#include <memory>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/reports/campaign_report.hpp"
#include "hinfmc/store/campaign_store.hpp"
#include "hinfmc/store/result_database.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/store/summarize.hpp"

namespace hinfmc::cli {

namespace {

/// Figures draw at most the first this many trial indices (their per-trial rows are held in
/// memory); the tables and statistics always use every stored trial. Keeps the memory of
/// `hinfmc run` flat in the number of trials.
constexpr std::int64_t kReportFigureTrials = 2000;

struct ReportOptions {
  std::string dir;
  std::string threads_text;
};

}  // namespace

void write_campaign_report(const std::string& dir, const vocabulary::CampaignSummary* summary,
                           int threads) {
  // A summary handed in was computed from this database by the process that wrote it.
  const study::ResultReader results =
      study::ResultReader::open_directory(dir, summary ? study::ResultReader::Integrity::WrittenHere
                                                       : study::ResultReader::Integrity::Verify);
  if (::access(dir.c_str(), W_OK) != 0)
    throw study::InputError(dir + ": the directory is not writable; cannot write the report");
  // One writer: a campaign still running here, or another report, would race this one.
  const study::CampaignLock lock(dir, "report");
  study::require_figure_directory(dir, "report");
  // Tables come from the summary (all trials); the per-trial rows feed only the figures.
  reports::ReportInput input;
  input.summary = summary ? *summary : study::summarize_campaign(results);
  const study::CampaignRecord campaign = results.campaign();
  // The design list is written by hinfmc; anything else (a damaged or edited database) is
  // named, not an internal error.
  const auto bad_design = [&](const std::string& what) {
    return study::InputError(study::results_database_path(dir) + ": its campaign.design_json " +
                             what + "; expected the design list hinfmc stored");
  };
  input.design = campaign.design_json.empty() ? reports::OrderedJson::array()
                                              : reports::OrderedJson::parse(campaign.design_json);
  input.title = "hinfmc campaign report: " + campaign.name;
  input.threads = threads;
  input.rows = results.metric_rows(kReportFigureTrials);
  input.representative = results.representative_series();
  try {
    reports::write_campaign_report(input, dir);
  } catch (const nlohmann::json::exception& error) {
    throw bad_design(std::string("does not have the expected fields (") + error.what() + ")");
  }
}

void add_report(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report", "Write report.md/html, tables.tex/csv and fig/ from DIR/results.sqlite");
  sub->add_option("dir", o->dir, "Campaign directory")->required();
  sub->add_option("--threads", o->threads_text,
                  "gnuplot processes drawing figures at once (default: one per core)");
  sub->callback([o] {
    const int threads =
        o->threads_text.empty()
            ? 0
            : static_cast<int>(parse_integer(o->threads_text, "--threads", 1, 1024));
    write_campaign_report(o->dir, nullptr, threads);
    std::cout << "report: " << o->dir
              << "/report.html (and report.md, tables.tex, tables.csv, fig/)\n";
  });
}

}  // namespace hinfmc::cli
