#pragma once
// The campaign report: what a reviewer of a robustness study reads. Everything here is a
// pure function of the data handed in (which the study layer reads from results.sqlite);
// reports never runs trials.
//
// Files written under `dir` by write_campaign_report():
//   report.md, report.html   one page (figures are the files under fig/): settings, gains, γ,
//                            statistical error tables, paired comparisons, failures, figures
//                            (the HTML embeds nothing remote; images are files under fig/)
//   tables.tex               booktabs tables;  tables.csv  the same numbers, one row a cell
//   fig/*.svg, fig/*.png     gnuplot figures of the headline metric (vocabulary/metrics.hpp)
//                            per plant and scenario: box plots per state and estimator;
//                            histograms of the paired differences; the metric vs payload and
//                            vs ‖ΔA‖ (scatter with binned median); convergence of the Monte
//                            Carlo mean with its 95 % CI; one representative trial
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

// The page model the report is built with; it declares html_escape(), which callers of this
// header have always been able to use.
#include "reports/document.hpp"
#include "vocabulary/campaign_summary.hpp"
#include "vocabulary/series.hpp"
#include "vocabulary/trial_rows.hpp"

namespace hinfmc::reports {

using OrderedJson = nlohmann::ordered_json;

struct ReportInput {
  /// The campaign summary (vocabulary/campaign_summary.hpp), as written to summary.json.
  vocabulary::CampaignSummary summary;
  /// The certified synthesis results stored with the campaign (synthesis::to_json per
  /// design: formulation, gamma, L[], certificate, solver, ...).
  OrderedJson design;
  /// The metric rows the figures draw, ordered by (trial, plant, scenario, estimator, state).
  std::vector<vocabulary::TrialRow> rows;
  std::vector<vocabulary::RepresentativeTrial> representative;
  std::string title = "hinfmc campaign report";
  /// gnuplot processes drawing figures at once (one per figure); 0 = one per core. A run's
  /// `--threads` is its report's too, so `--threads 1` keeps to one core throughout.
  int threads = 0;
};

/// Writes the files listed in the header comment into `dir` (created if needed; fig/
/// inside it). Existing report files are replaced atomically. Throws std::runtime_error
/// when a file cannot be written or gnuplot fails.
void write_campaign_report(const ReportInput& input, const std::string& dir);

}  // namespace hinfmc::reports
