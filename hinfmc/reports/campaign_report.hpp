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
//   fig/*.svg, fig/*.png     gnuplot figures of the headline metric (vocabulary/metric_table.hpp)
//                            per plant and scenario: box plots per state and estimator;
//                            histograms of the paired differences; the metric vs payload and
//                            vs ‖ΔA‖ (scatter with binned median); convergence of the Monte
//                            Carlo mean with its 95 % CI; one representative trial
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

// The page model the report is built with; it declares html_escape(), which callers of this
// header have always been able to use.
#include "hinfmc/reports/document.hpp"
#include "hinfmc/reports/report_input.hpp"

namespace hinfmc::reports {

/// Writes the files listed in the header comment into `dir` (created if needed; fig/
/// inside it). Existing report files are replaced atomically. Throws std::runtime_error
/// when a file cannot be written or gnuplot fails.
void write_campaign_report(const ReportInput& input, const std::string& dir);

}  // namespace hinfmc::reports
