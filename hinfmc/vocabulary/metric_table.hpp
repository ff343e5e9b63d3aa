#pragma once
// The per-trial error metrics, declared once (DESIGN.md §7, §11). Each is computed per trial,
// estimator and state by model/metric_accumulator.cpp; its name is the database column, the export
// column and the summary's "metric" value, and its label, direction and format are what
// every table and figure prints. Adding a metric is one entry here plus its computation in
// model/metric_accumulator.cpp; the store, export, summary, regress and report tables follow.
//
// The headline is the steady-state RMSE over [T_s, T]: a full-horizon RMSE is dominated by
// the initial error x̂₀ − x₀ (one sample of an error of 1 alone gives 1/√1001 = 0.0316), and
// NRMSE and R² divide by the signal's range or variance (the same error sequence scores
// R² = 0.27 on a 0.125 rad signal and 0.9998 on a 27 rad one), so they are kept for the
// paper's tables only and flagged `scale_dependent`.
//
// Beside the metrics, each estimator run has an outcome: whether it diverged and when
// (kDivergedColumn, kDivergedAtColumn), stored next to the metrics.
//
// Thread safety: the table is immutable; every function is pure.
#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "hinfmc/statistics/statistics.hpp"

namespace hinfmc::vocabulary {

enum class MetricId { SteadyRmse, Rmse, PeakError, ConvergenceTime, Nrmse, R2 };

struct MetricInfo {
  MetricId id;
  const char* name;   ///< column and key spelling ("steady_rmse")
  const char* label;  ///< for readers ("steady RMSE")
  const char* latex;  ///< for tables.tex
  const char* unit;   ///< "" (the state's unit), "s", "%", or "1" (dimensionless)
  statistics::Better better;
  int digits;  ///< decimals in the fixed-width terminal tables
  /// NRMSE and R²: they measure the signal's range as much as the estimator.
  bool scale_dependent;
  /// Convergence time: +∞ ("never") is a value, counted apart from the statistics.
  bool may_be_infinite;
  const char* description;
};

inline constexpr std::array<MetricInfo, 6> kMetrics{{
    {MetricId::SteadyRmse, "steady_rmse", "steady RMSE", "steady RMSE", "",
     statistics::Better::Lower, 5, false, false,
     "root-mean-square error over the steady-state window [T_s, T] ([metrics] steady_from)"},
    {MetricId::Rmse, "rmse", "RMSE", "RMSE", "", statistics::Better::Lower, 4, false, false,
     "root-mean-square error over the whole horizon [0, T] (the paper's; includes the "
     "initial transient)"},
    {MetricId::PeakError, "peak_error", "peak error", "peak error", "", statistics::Better::Lower,
     4, false, false, "largest |x − x̂| over the steady-state window [T_s, T]"},
    {MetricId::ConvergenceTime, "convergence_time", "convergence time (s)", "$t_c$ (s)", "s",
     statistics::Better::Lower, 3, false, true,
     "first time after which |x − x̂| stays below max(band × steady RMSE, floor) up to T; "
     "+inf (never) when the last sample is outside the band"},
    {MetricId::Nrmse, "nrmse", "NRMSE (%)", "NRMSE (\\%)", "%", statistics::Better::Lower, 2, true,
     false, "full-horizon RMSE over the true state's range, in percent (scale-dependent)"},
    {MetricId::R2, "r2", "R²", "$R^2$", "1", statistics::Better::Higher, 4, true, false,
     "coefficient of determination of the estimate over the whole horizon (scale-dependent)"},
}};
inline constexpr std::size_t kMetricCount = kMetrics.size();

/// The metric every finding, figure, verdict and terminal table's win rate and p-value
/// refer to.
inline constexpr MetricId kHeadlineMetric = MetricId::SteadyRmse;

/// The outcome columns stored with each estimator run beside the metrics.
inline constexpr const char* kDivergedColumn = "diverged";
inline constexpr const char* kDivergedAtColumn = "diverged_at";

const MetricInfo& info(MetricId id);
inline std::size_t index_of(MetricId id) {
  return static_cast<std::size_t>(id);
}
std::optional<MetricId> find_metric(const std::string& name);

/// One value per metric, in table order.
template <typename T>
using PerMetric = std::array<T, kMetricCount>;

}  // namespace hinfmc::vocabulary
