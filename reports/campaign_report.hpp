#pragma once
// The campaign report: what a reviewer of a robustness study reads. Everything here is a
// pure function of the data handed in (which the study layer reads from results.sqlite);
// reports never runs trials.
//
// Files written under `dir` by write_campaign_report():
//   report.md, report.html   one self-contained page: settings, certified gains and γ,
//                            statistical error tables, paired comparison, failures, figures
//                            (the HTML embeds nothing remote; images are files under fig/)
//   tables.tex               booktabs tables;  tables.csv  the same numbers, one row a cell
//   fig/*.svg, fig/*.png     gnuplot figures: RMSE box plots per state (H∞ vs EKF) per plant
//                            and scenario; histogram of the paired RMSE difference; RMSE vs
//                            payload and vs ‖ΔA‖ (scatter with binned median); convergence of
//                            the Monte Carlo mean with its 95 % CI; one representative trial
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

// The page model the report is built with; it declares html_escape(), which callers of this
// header have always been able to use.
#include "reports/document.hpp"

namespace hinfmc::reports {

using OrderedJson = nlohmann::ordered_json;

/// One stored metric row (one trial, plant, scenario, estimator, state).
struct MetricRow {
  long long trial = 0;
  std::string plant, scenario, estimator;  ///< estimator: "hinf" or "ekf"
  int state = 1;                           ///< 1..4
  double payload = 0, delta_a_norm = 0;    ///< the trial's sampled uncertainty
  double rmse = 0, nrmse = 0, r2 = 0;      ///< NaN when the estimator diverged
};

/// The stored time series of the representative trial of one plant and scenario.
struct SeriesRow {
  double t;
  double x[4], hinf[4], ekf[4];
};
struct RepresentativeTrial {
  std::string plant, scenario;
  long long trial = 0;
  std::vector<SeriesRow> rows;
};

struct ReportInput {
  /// The campaign summary (study/campaign_summary.hpp: campaign, design, groups, paired,
  /// failures), exactly as written to summary.json.
  OrderedJson summary;
  /// The certified synthesis results stored with the campaign (synthesis::to_json per
  /// design: formulation, gamma, L[], certificate, solver, ...).
  OrderedJson design;
  /// Every metric row, ordered by (trial, plant, scenario, estimator, state).
  std::vector<MetricRow> rows;
  std::vector<RepresentativeTrial> representative;
  std::string title = "hinfmc campaign report";
};

/// Writes the files listed in the header comment into `dir` (created if needed; fig/
/// inside it). Existing report files are replaced atomically. Throws std::runtime_error
/// when a file cannot be written or gnuplot fails.
void write_campaign_report(const ReportInput& input, const std::string& dir);

}  // namespace hinfmc::reports
