#pragma once
// The computation of the vocabulary's metrics (vocabulary/metrics.hpp; DESIGN.md §7), accumulated
// in one pass over the samples (no time series kept), per state j over samples k = k₀..N (k₀ =
// first sample at or after the burn-in time):
//   RMSE_j  = √( mean_k (x_j − x̂_j)² )
//   NRMSE_j = RMSE_j / (max_k x_j − min_k x_j) · 100 %
//   R²_j    = 1 − Σ_k (x_j − x̂_j)² / Σ_k (x_j − x̄_j)²
// Sums of squares about the mean use Welford's update, which stays accurate when the
// state's mean is large compared with its spread.
#include <array>
#include <cstdint>
#include <limits>

#include "sim/nlpv_model.hpp"
#include "vocabulary/metrics.hpp"

namespace hinfmc::study {

/// Every metric of the vocabulary per state: values[metric][j] for x_{j+1}.
struct StateMetrics {
  vocabulary::PerMetric<std::array<double, sim::kStates>> values{};

  std::array<double, sim::kStates>& operator[](vocabulary::MetricId metric) {
    return values[vocabulary::index_of(metric)];
  }
  const std::array<double, sim::kStates>& operator[](vocabulary::MetricId metric) const {
    return values[vocabulary::index_of(metric)];
  }
  /// Every value NaN (an estimator that diverged has no metric).
  void invalidate();
};

class MetricsAccumulator {
 public:
  void add(const sim::State& x, const sim::State& x_hat);
  StateMetrics result() const;
  std::int64_t count() const { return n_; }

 private:
  std::int64_t n_ = 0;
  sim::State squared_error_ = sim::State::Zero();
  sim::State mean_ = sim::State::Zero();
  sim::State m2_ = sim::State::Zero();  // Σ (x − x̄)², Welford
  sim::State min_ = sim::State::Constant(std::numeric_limits<double>::infinity());
  sim::State max_ = sim::State::Constant(-std::numeric_limits<double>::infinity());
};

}  // namespace hinfmc::study
