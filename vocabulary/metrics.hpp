#pragma once
// The per-trial error metrics, declared once (DESIGN.md §7). Each is computed per trial,
// estimator and state by study/metrics.cpp; its name is the database column, the export
// column and the summary's "metric" value, and its label, direction and format are what
// every table and figure prints. Adding a metric is one entry here plus its computation in
// study/metrics.cpp; the store, export, summary, regress and report tables follow.
//
// Beside the metrics, each estimator run has an outcome: whether it diverged and when
// (kDivergedColumn, kDivergedAtColumn), stored next to the metrics.
//
// Thread safety: the table is immutable; every function is pure.
#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "statistics/statistics.hpp"

namespace hinfmc::vocabulary {

enum class MetricId { Rmse, Nrmse, R2 };

struct MetricInfo {
  MetricId id;
  const char* name;   ///< column and key spelling ("rmse")
  const char* label;  ///< for readers ("NRMSE (%)")
  const char* latex;  ///< for tables.tex
  const char* unit;   ///< "" (the state's unit), "%", or "1" (dimensionless)
  statistics::Better better;
  int digits;  ///< decimals in the fixed-width terminal tables
  const char* description;
};

inline constexpr std::array<MetricInfo, 3> kMetrics{{
    {MetricId::Rmse, "rmse", "RMSE", "RMSE", "", statistics::Better::Lower, 4,
     "root-mean-square estimation error over the metric window"},
    {MetricId::Nrmse, "nrmse", "NRMSE (%)", "NRMSE (\\%)", "%", statistics::Better::Lower, 2,
     "RMSE over the true state's range, in percent (scale-dependent)"},
    {MetricId::R2, "r2", "R²", "$R^2$", "1", statistics::Better::Higher, 4,
     "coefficient of determination of the estimate (scale-dependent)"},
}};
inline constexpr std::size_t kMetricCount = kMetrics.size();

/// The metric the figures draw and the terminal tables' win rate and p-value refer to.
inline constexpr MetricId kHeadlineMetric = MetricId::Rmse;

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
