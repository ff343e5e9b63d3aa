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

void StateMetrics::invalidate() {
  for (auto& metric : values) metric.fill(std::numeric_limits<double>::quiet_NaN());
}

StateMetrics MetricsAccumulator::result() const {
  using vocabulary::MetricId;
  StateMetrics metrics;
  if (n_ == 0) {
    metrics.invalidate();
    return metrics;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < sim::kStates; ++j) {
    const double rmse = std::sqrt(squared_error_[j] / static_cast<double>(n_));
    const double range = max_[j] - min_[j];
    metrics[MetricId::Rmse][j] = rmse;
    metrics[MetricId::Nrmse][j] = range > 0 ? 100.0 * rmse / range : nan;
    metrics[MetricId::R2][j] = m2_[j] > 0 ? 1.0 - squared_error_[j] / m2_[j] : nan;
  }
  return metrics;
}

}  // namespace hinfmc::study
