#pragma once
// The statistical error tables of a campaign, computed exactly from the stored rows (one
// group's values in memory at a time, so memory does not grow with the time series — none
// are stored — and grows only with one group's trial count):
//   groups[]  per (plant, scenario, estimator, state, metric): n, mean, std, ci95, min, p05,
//             median, p95, max over the trials where the metric is defined (not diverged)
//   paired[]  per (plant, scenario, state, metric): H∞ − EKF on the same trials: mean_diff,
//             ci95, win_rate (H∞ better: lower RMSE/NRMSE, higher R²), wilcoxon_p
//   failures  failed trials with reasons, diverged runs per estimator
#include <nlohmann/json.hpp>
#include <string>

#include "study/result_store.hpp"

namespace hinfmc::study {

using OrderedJson = nlohmann::ordered_json;

/// The summary of the campaign in `db` (see the header comment for the keys).
OrderedJson summarize_campaign(Database& db);

/// The paper-style tables (State | RMSE H∞ EKF | NRMSE | R² | win rate | p) for printing.
std::string format_tables(const OrderedJson& summary);

/// Reads DIR/results.sqlite, writes DIR/summary.json atomically, returns the summary.
OrderedJson write_summary(const std::string& dir);

}  // namespace hinfmc::study
