#include "study/metrics.hpp"

#include <cmath>

namespace hinfmc::study {

void MetricsAccumulator::add(const sim::State& x, const sim::State& x_hat) {
  ++n_;
  squared_error_ += (x - x_hat).cwiseAbs2();
  const sim::State delta = x - mean_;
  mean_ += delta / static_cast<double>(n_);
  m2_ += delta.cwiseProduct(x - mean_);
  min_ = min_.cwiseMin(x);
  max_ = max_.cwiseMax(x);
}

StateMetrics MetricsAccumulator::result() const {
  StateMetrics metrics;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < sim::kStates; ++j) {
    if (n_ == 0) {
      metrics.rmse[j] = metrics.nrmse[j] = metrics.r2[j] = nan;
      continue;
    }
    metrics.rmse[j] = std::sqrt(squared_error_[j] / static_cast<double>(n_));
    const double range = max_[j] - min_[j];
    metrics.nrmse[j] = range > 0 ? 100.0 * metrics.rmse[j] / range : nan;
    metrics.r2[j] = m2_[j] > 0 ? 1.0 - squared_error_[j] / m2_[j] : nan;
  }
  return metrics;
}

}  // namespace hinfmc::study
