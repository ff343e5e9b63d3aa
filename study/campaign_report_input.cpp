#include "study/campaign_report_input.hpp"

#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "study/campaign_summary.hpp"
#include "study/commands.hpp"
#include "study/errors.hpp"

namespace hinfmc::study {

reports::ReportInput read_report_input(Database& db) {
  // Tables come from the summary (all trials); the per-trial rows feed only the figures.
  reports::ReportInput input;
  input.summary = summarize_campaign(db);
  const CampaignRecord campaign = read_campaign(db);
  input.design = campaign.design_json.empty() ? reports::OrderedJson::array()
                                              : reports::OrderedJson::parse(campaign.design_json);
  input.title = "hinfmc campaign report: " + campaign.name;
  {
    Statement s(db,
                "SELECT m.trial, m.plant, m.scenario, m.estimator, m.state, t.payload, "
                "t.delta_a_norm, m.rmse, m.nrmse, m.r2 FROM metrics m JOIN trials t ON t.trial = "
                "m.trial AND t.plant = m.plant AND t.scenario = m.scenario WHERE m.trial < ? "
                "ORDER BY m.trial, m.plant, m.scenario, m.estimator, m.state");
    s.bind(1, kReportFigureTrials);
    while (s.step()) {
      reports::MetricRow row;
      row.trial = s.integer(0);
      row.plant = s.text(1);
      row.scenario = s.text(2);
      row.estimator = s.text(3);
      row.state = static_cast<int>(s.integer(4));
      row.payload = s.real(5);
      row.delta_a_norm = s.real(6);
      row.rmse = s.real(7);
      row.nrmse = s.real(8);
      row.r2 = s.real(9);
      input.rows.push_back(std::move(row));
    }
  }
  Statement s(db,
              "SELECT plant, scenario, trial, t, x1, x2, x3, x4, hinf_x1, hinf_x2, hinf_x3, "
              "hinf_x4, ekf_x1, ekf_x2, ekf_x3, ekf_x4 FROM series ORDER BY plant, scenario, k");
  while (s.step()) {
    if (input.representative.empty() || input.representative.back().plant != s.text(0) ||
        input.representative.back().scenario != s.text(1)) {
      input.representative.push_back({s.text(0), s.text(1), s.integer(2), {}});
    }
    reports::SeriesRow row{};
    row.t = s.real(3);
    for (int j = 0; j < 4; ++j) {
      row.x[j] = s.real(4 + j);
      row.hinf[j] = s.real(8 + j);
      row.ekf[j] = s.real(12 + j);
    }
    input.representative.back().rows.push_back(row);
  }
  return input;
}

void write_report(const std::string& dir) {
  auto db = open_results_read_only(results_database_path(dir));
  const reports::ReportInput input = read_report_input(*db);
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(dir + ": the directory is not writable; cannot write the report");
  reports::write_campaign_report(input, dir);
}

namespace {

struct ReportOptions {
  std::string dir;
};

}  // namespace

void add_report(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report", "Write report.md/html, tables.tex/csv and fig/ from DIR/results.sqlite");
  sub->add_option("dir", o->dir, "Campaign directory")->required();
  sub->callback([o] {
    write_report(o->dir);
    std::cout << "report: " << o->dir
              << "/report.html (and report.md, tables.tex, tables.csv, fig/)\n";
  });
}

}  // namespace hinfmc::study
