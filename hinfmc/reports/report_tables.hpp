#pragma once
// Internal to reports/: the cases of a report and the number formats shared by report.md,
// report.html, tables.tex and tables.csv, so every output prints a value the same way and
// every value comes from the summary handed in.
//
// Thread safety: pure functions of their arguments.
#include <string>
#include <vector>

#include "hinfmc/reports/document.hpp"
#include "hinfmc/reports/report_input.hpp"

namespace hinfmc::reports::detail {

/// One plant × scenario of the campaign. `key` is the plant and scenario joined by '_' with
/// every character outside [A-Za-z0-9.-] replaced by '_' (made unique by a numeric suffix),
/// so it can name figure files.
struct Case {
  std::string plant, scenario, measurement, key;
  std::int64_t sweep_point = vocabulary::Case::kNoSweep;  ///< a sweep's point, else kNoSweep
  vocabulary::Case id() const { return {plant, scenario, measurement, sweep_point}; }
  /// Whether a stored row or series belongs to this case.
  template <typename Row>
  bool holds(const Row& row) const {
    return row.plant == plant && row.scenario == scenario && row.measurement == measurement &&
           row.sweep_point == sweep_point;
  }
};

/// The plant × scenario × measurement cases (× sweep point in a sweep, the key then ending in
/// "_point-k") in the order the summary's groups list them, then any that only the metric
/// rows or representative trials name.
std::vector<Case> report_cases(const ReportInput& input);

/// A cell's statistic, NaN when the cell is absent.
double mean_of(const vocabulary::GroupCell* cell);

/// `value` with `digits` significant digits, trailing zeros kept ("%#.4g"), so a column
/// reads with one precision; "n/a" for NaN.
std::string significant(double value, int digits = 4);
/// A swept value as written: "%.6g" (0.0001, 1e-05, 2.5); "n/a" for NaN.
std::string compact(double value);
/// A p-value as "%.2g"; "n/a" for NaN.
std::string p_value_text(double p);
/// A JSON value as text: strings without quotes, null as "null", the rest compact JSON.
std::string json_text(const OrderedJson& value);

/// "H∞ vs EKF": a comparison's heading.
std::string comparison_label(vocabulary::EstimatorId estimator, vocabulary::EstimatorId reference);

/// tables.tex: per case the paper's layout (State | every metric × every estimator, mean ±
/// CI95), then each paired comparison; booktabs rules.
std::string latex_tables(const vocabulary::CampaignSummary& summary,
                         const std::vector<Case>& cases);

/// tables.csv: a header, then one row per group cell and one per paired cell (estimator
/// "<a>-<b>", mean = mean difference a − b), numbers with 17 significant digits so they read
/// back exactly; undefined values are empty fields.
std::string csv_tables(const vocabulary::CampaignSummary& summary);

}  // namespace hinfmc::reports::detail
