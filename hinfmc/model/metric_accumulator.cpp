#include "hinfmc/model/metric_accumulator.hpp"

#include <cmath>
#include <stdexcept>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

MetricsAccumulator::MetricsAccumulator(MetricSettings settings, double dt, double duration,
                                       const sim::State& bands)
    : settings_(settings),
      dt_(dt),
      steady_from_(settings.steady_from_for(duration) - 1e-3 * dt),
      judged_until_(duration - settings.convergence_dwell + 1e-3 * dt),
      bands_(bands) {
  last_out_.fill(-std::numeric_limits<double>::infinity());
}

sim::State state_scales(const MetricSettings& settings, const sim::OutputMatrix& C,
                        double measurement_noise) {
  sim::State scales;
  for (int j = 0; j < sim::kStates; ++j) {
    bool measured = false;
    for (Eigen::Index r = 0; r < C.rows(); ++r) measured = measured || C(r, j) != 0;
    scales[j] = measured ? measurement_noise : settings.rate_scale;
  }
  return scales;
}

sim::State convergence_bands(const MetricSettings& settings, const sim::OutputMatrix& C,
                             double measurement_noise) {
  const sim::State scales = state_scales(settings, C, measurement_noise);
  sim::State bands;
  for (int j = 0; j < sim::kStates; ++j)
    bands[j] = std::max(settings.convergence_band * scales[j], settings.convergence_floor);
  return bands;
}

void TruthAccumulator::add(const sim::State& x) {
  ++n_;
  const sim::State delta = x - mean_;
  mean_ += delta / static_cast<double>(n_);
  m2_ += delta.cwiseProduct(x - mean_);
  min_ = min_.cwiseMin(x);
  max_ = max_.cwiseMax(x);
}

void MetricsAccumulator::add(double t, const sim::State& x, const sim::State& x_hat) {
  truth_.add(x);
  add_error(t, x, x_hat);
}

void MetricsAccumulator::add_error(double t, const sim::State& x, const sim::State& x_hat) {
  ++n_;
  const sim::State error = x - x_hat;
  squared_error_ += error.cwiseAbs2();
  if (t >= steady_from_) {
    ++steady_n_;
    steady_squared_error_ += error.cwiseAbs2();
    peak_ = peak_.cwiseMax(error.cwiseAbs());
  }
  for (int j = 0; j < sim::kStates; ++j) {
    const auto s = static_cast<std::size_t>(j);
    const bool outside = !(std::abs(error[j]) <= bands_[j]);  // NaN is outside
    if (outside && t < judged_until_) {
      out_since_[s] = true;
      last_out_[s] = t;
    } else if (!outside) {
      out_since_[s] = false;
    }
  }
}

void StateMetrics::invalidate() {
  for (auto& metric : values) metric.fill(std::numeric_limits<double>::quiet_NaN());
}

StateMetrics MetricsAccumulator::result(const TruthAccumulator& truth) const {
  using vocabulary::MetricId;
  StateMetrics metrics;
  if (truth.n_ != n_)
    throw std::logic_error("MetricsAccumulator::result: the truth saw other samples");
  if (n_ == 0 || steady_n_ == 0) {
    metrics.invalidate();
    return metrics;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < sim::kStates; ++j) {
    const double rmse = std::sqrt(squared_error_[j] / static_cast<double>(n_));
    const double steady_rmse = std::sqrt(steady_squared_error_[j] / static_cast<double>(steady_n_));
    const double range = truth.max_[j] - truth.min_[j];
    metrics[MetricId::SteadyRmse][j] = steady_rmse;
    metrics[MetricId::Rmse][j] = rmse;
    metrics[MetricId::PeakError][j] = peak_[j];
    metrics[MetricId::Nrmse][j] = range > 0 ? 100.0 * rmse / range : nan;
    metrics[MetricId::R2][j] = truth.m2_[j] > 0 ? 1.0 - squared_error_[j] / truth.m2_[j] : nan;

    const auto s = static_cast<std::size_t>(j);
    double convergence = 0.0;
    if (out_since_[s])
      convergence = std::numeric_limits<double>::infinity();  // censored at the horizon
    else if (last_out_[s] > -std::numeric_limits<double>::infinity())
      convergence = last_out_[s] + dt_;
    metrics[MetricId::ConvergenceTime][j] = convergence;
  }
  return metrics;
}

}  // namespace hinfmc::study
