#pragma once
// Internal to reports/: the look-ups into the campaign summary and the number formats shared
// by report.md, report.html, tables.tex and tables.csv, so every output prints a value the
// same way and every value comes from the summary handed in.
//
// Thread safety: pure functions of their arguments.
#include <string>
#include <vector>

#include "reports/campaign_report.hpp"

namespace hinfmc::reports::detail {

/// The metrics of DESIGN.md §7 in table order, and the estimators compared.
inline const char* const kMetrics[3] = {"rmse", "nrmse", "r2"};
inline const char* const kEstimators[2] = {"hinf", "ekf"};

/// One plant × scenario of the campaign. `key` is the plant and scenario joined by '_' with
/// every character outside [A-Za-z0-9.-] replaced by '_' (made unique by a numeric suffix),
/// so it can name figure files.
struct Case {
  std::string plant, scenario, key;
};

/// The plant × scenario pairs in the order the summary's groups list them, then any that
/// only the metric rows or representative trials name.
std::vector<Case> report_cases(const ReportInput& input);

/// The groups[] entry (estimator "hinf"/"ekf") or paired[] entry, or nullptr when absent.
const OrderedJson* find_group(const OrderedJson& summary, const Case& c,
                              const std::string& estimator, int state, const std::string& metric);
const OrderedJson* find_paired(const OrderedJson& summary, const Case& c, int state,
                               const std::string& metric);

/// `entry[key]` as a number; NaN when the entry, the key or the value is missing or null
/// (the summary writes undefined statistics as null).
double number(const OrderedJson* entry, const char* key);

/// `value` with `digits` significant digits, trailing zeros kept ("%#.4g"), so a column
/// reads with one precision; "n/a" for NaN.
std::string significant(double value, int digits = 4);
/// A p-value as "%.2g"; "n/a" for NaN.
std::string p_value_text(double p);
/// A JSON value as text: strings without quotes, null as "null", the rest compact JSON.
std::string json_text(const OrderedJson& value);

/// "RMSE", "NRMSE (%)", "R²" for "rmse", "nrmse", "r2"; "H∞"/"EKF" for "hinf"/"ekf".
std::string metric_label(const std::string& metric);
std::string estimator_label(const std::string& estimator);

/// tables.tex: per case the paper's layout (State | RMSE H∞ EKF | NRMSE(%) H∞ EKF | R² H∞
/// EKF, mean ± CI95), then the paired comparison; booktabs rules.
std::string latex_tables(const OrderedJson& summary, const std::vector<Case>& cases);

/// tables.csv: a header, then one row per groups[] cell (estimator hinf/ekf) and one per
/// paired[] cell (estimator "hinf-ekf", mean = mean difference H∞ − EKF), numbers with 17
/// significant digits so they read back exactly; undefined values are empty fields.
std::string csv_tables(const OrderedJson& summary);

}  // namespace hinfmc::reports::detail
