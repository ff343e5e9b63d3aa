#pragma once
// The per-step series row of a trial, declared once: the time, the true state and every
// estimator's estimate. Its columns (t, x1..x4, then <estimator>_x1..x4 for every entry of
// the estimator table, in table order) are the database's `series` table, the report's
// series CSV and the time-series figure's columns. An estimator a campaign did not run
// has NaN (NULL) in its columns.
//
// Thread safety: pure functions and immutable layout.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/estimator_table.hpp"

namespace hinfmc::vocabulary {

inline constexpr int kSeriesStates = 4;
/// t, the true state, and one estimate per estimator.
inline constexpr std::size_t kSeriesWidth = 1 + kSeriesStates * (1 + kEstimatorCount);

using SeriesRow = std::array<double, kSeriesWidth>;

inline constexpr std::size_t kSeriesTime = 0;
/// Column of the true state x_{j+1} (j = 0..3).
constexpr std::size_t series_truth(int j) {
  return 1 + static_cast<std::size_t>(j);
}
/// Column of estimator e's estimate of x_{j+1}.
constexpr std::size_t series_estimate(EstimatorId e, int j) {
  return 1 + kSeriesStates * (1 + static_cast<std::size_t>(e)) + static_cast<std::size_t>(j);
}

/// The column names in order: "t", "x1".."x4", "hinf_x1", ...
const std::vector<std::string>& series_columns();

/// The stored series of one trial of one plant and scenario (the representative trial).
struct RepresentativeTrial {
  std::string plant, scenario;
  std::string measurement = "full";
  long long trial = 0;
  std::vector<SeriesRow> rows;
  long long sweep_point = -1;  ///< the sweep point, -1 in a plain campaign
};

}  // namespace hinfmc::vocabulary
