#include "hinfmc/model/metric_accumulator.hpp"

#include <cmath>
#include <stdexcept>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

MetricsAccumulator::MetricsAccumulator(MetricSettings settings, double dt, double duration)
    : settings_(settings), dt_(dt), steady_from_(settings.steady_from_for(duration) - 1e-3 * dt) {}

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
  last_t_ = t;
  const sim::State error = x - x_hat;
  squared_error_ += error.cwiseAbs2();
  if (t >= steady_from_) {
    ++steady_n_;
    steady_squared_error_ += error.cwiseAbs2();
    peak_ = peak_.cwiseMax(error.cwiseAbs());
  }
  for (int j = 0; j < sim::kStates; ++j) {
    const double magnitude = std::abs(error[j]);
    // A sample at or below the floor is inside every band (band >= floor), and so is every
    // sample it would pop: leaving both out changes no convergence time.
    if (magnitude <= settings_.convergence_floor) continue;
    std::vector<Excursion>& stack = suffix_maxima_[static_cast<std::size_t>(j)];
    while (!stack.empty() && stack.back().magnitude <= magnitude) stack.pop_back();
    stack.push_back({t, magnitude});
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

    // The last excursion above the band is the latest suffix maximum above it (magnitudes
    // decrease along the stack, so it is the last entry still above the band).
    const double band =
        std::max(settings_.convergence_band * steady_rmse, settings_.convergence_floor);
    const std::vector<Excursion>& stack = suffix_maxima_[static_cast<std::size_t>(j)];
    const Excursion* last_out = nullptr;
    for (const Excursion& e : stack)
      if (e.magnitude > band) last_out = &e;
    double convergence = 0.0;
    if (last_out)
      convergence =
          last_out->t >= last_t_ ? std::numeric_limits<double>::infinity() : last_out->t + dt_;
    metrics[MetricId::ConvergenceTime][j] = convergence;
  }
  return metrics;
}

}  // namespace hinfmc::study
