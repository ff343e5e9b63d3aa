// Streaming metrics against two-pass formulas computed here, and against a series worked by
// hand (steady-state RMSE, peak error, convergence time, "never").
#include "hinfmc/model/metric_accumulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace hinfmc::study {
namespace {

using hinfmc::vocabulary::MetricId;

MetricSettings window(double steady_from, double dwell = 0.1) {
  MetricSettings settings;
  settings.steady_from = steady_from;
  settings.convergence_dwell = dwell;
  return settings;
}

const sim::State kBands = sim::State::Constant(0.015);

TEST(Metrics, MatchTwoPassFormulas) {
  std::vector<sim::State> x, x_hat;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k;
    x.emplace_back(100 + std::sin(t), std::cos(3 * t), t * t, -2 + 0.1 * t);
    x_hat.emplace_back(100 + std::sin(t) + 0.01 * std::cos(7 * t), std::cos(3 * t) + 0.05,
                       t * t * 1.01, -2 + 0.1 * t - 0.02 * std::sin(t));
  }
  MetricsAccumulator accumulator(window(2.0), 0.01, 10.0, kBands);
  for (std::size_t k = 0; k < x.size(); ++k) accumulator.add(0.01 * k, x[k], x_hat[k]);
  const StateMetrics m = accumulator.result();
  const double n = static_cast<double>(x.size());
  for (int j = 0; j < 4; ++j) {
    double sse = 0, mean = 0, lo = 1e300, hi = -1e300, steady_sse = 0, peak = 0;
    int steady_n = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double e = x[k][j] - x_hat[k][j];
      sse += e * e;
      if (k >= 200) steady_sse += e * e, ++steady_n, peak = std::max(peak, std::abs(e));
      mean += x[k][j] / n;
      lo = std::min(lo, x[k][j]);
      hi = std::max(hi, x[k][j]);
    }
    double sst = 0;
    for (const auto& xk : x) sst += (xk[j] - mean) * (xk[j] - mean);
    const double rmse = std::sqrt(sse / n);
    const double steady = std::sqrt(steady_sse / steady_n);
    EXPECT_EQ(steady_n, 801);
    EXPECT_NEAR(m[MetricId::Rmse][j], rmse, 1e-14 * rmse);
    EXPECT_NEAR(m[MetricId::SteadyRmse][j], steady, 1e-14 * steady);
    EXPECT_EQ(m[MetricId::PeakError][j], peak);
    EXPECT_NEAR(m[MetricId::Nrmse][j], 100 * rmse / (hi - lo), 1e-12 * m[MetricId::Nrmse][j]);
    EXPECT_NEAR(m[MetricId::R2][j], 1 - sse / sst, 1e-12);
  }
}

// Δt = 0.1 s, samples t = 0 .. 1 s, T_s = 0.5 s, bands (0.04, 0.4, 0.01, 0.01), dwell 0.2 s:
// exits that begin at t >= 0.8 s are not judged.
TEST(Metrics, SteadyRmsePeakAndConvergenceTimeOfAHandWorkedSeries) {
  const std::vector<std::array<double, 4>> errors = {
      {1.0, 0, 0, 0.2},        {0.5, 0, 0, 0.001},     {0.3, 0, 0.02, -0.001},
      {-0.2, 0, 0.02, 0.002},  {0.05, 0, 0.02, 0.0},   {0.02, 0, 0.02, 0.001},
      {-0.03, 0, 0.02, 0.0},   {0.01, 0, 0.02, 0.001}, {0.02, 0, 0.02, -0.001},
      {-0.01, 0, 0.02, 0.002}, {0.0, 0.5, 0.02, 0.0}};
  MetricsAccumulator accumulator(window(0.5, 0.2), 0.1, 1.0, sim::State(0.04, 0.4, 0.01, 0.01));
  for (std::size_t k = 0; k < errors.size(); ++k) {
    const sim::State x(1, 2, 3, 4);
    const sim::State e(errors[k][0], errors[k][1], errors[k][2], errors[k][3]);
    accumulator.add(0.1 * static_cast<double>(k), x, x - e);
  }
  const StateMetrics m = accumulator.result();
  EXPECT_EQ(accumulator.steady_count(), 6);
  // x1: steady window e = .02 −.03 .01 .02 −.01 0 → Σe² = 0.0019, RMSE = √(0.0019/6);
  // band 0.04: the last sample outside is t = 0.4 (0.05) → t_c = 0.5 s.
  EXPECT_NEAR(m[MetricId::SteadyRmse][0], std::sqrt(0.0019 / 6), 1e-15);
  EXPECT_NEAR(m[MetricId::Rmse][0], std::sqrt(1.3844 / 11), 1e-15);
  EXPECT_NEAR(m[MetricId::PeakError][0], 0.03, 1e-15);
  EXPECT_NEAR(m[MetricId::ConvergenceTime][0], 0.5, 1e-12);
  // x2: only the last sample is off (0.5 > 0.4), at t = 1.0 >= T − dwell: not judged, so it
  // converged from the start — one outlier at the horizon is not "never".
  EXPECT_EQ(m[MetricId::ConvergenceTime][1], 0.0);
  EXPECT_EQ(m[MetricId::PeakError][1], 0.5);
  // x3: outside (0.02 > 0.01) from t = 0.2 to the end: censored.
  EXPECT_EQ(m[MetricId::ConvergenceTime][2], std::numeric_limits<double>::infinity());
  // x4: only t = 0 (0.2) is outside → 0.1 s.
  EXPECT_NEAR(m[MetricId::ConvergenceTime][3], 0.1, 1e-12);
}

// The one-pass rule against a brute force on random series, decaying ones included: the last
// sample outside the band among those before T − dwell; censored when every sample from the
// start of that exit to the end is outside.
TEST(Metrics, ConvergenceTimeEqualsTheBruteForceLastJudgedExcursion) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal;
  const sim::State bands(3e-3, 5e-3, 4e-3, 2e-3);
  for (int series = 0; series < 60; ++series) {
    const double decay = series % 3 == 0 ? 0.0 : 0.02 * (series % 7);
    const double noise = series % 5 == 0 ? 0.0 : 1e-3 * (1 + series % 4);
    const double dwell = 0.05 * (series % 4);
    std::vector<sim::State> e;
    for (int k = 0; k <= 400; ++k) {
      sim::State ek;
      for (int j = 0; j < 4; ++j) ek[j] = (j + 1) * std::exp(-decay * k) + noise * normal(random);
      e.push_back(ek);
    }
    MetricsAccumulator accumulator(window(1.0, dwell), 0.01, 4.0, bands);
    for (std::size_t k = 0; k < e.size(); ++k) accumulator.add(0.01 * k, sim::State::Zero(), -e[k]);
    const StateMetrics m = accumulator.result();
    for (int j = 0; j < 4; ++j) {
      int last = -1;
      for (std::size_t k = 0; k < e.size(); ++k)
        if (std::abs(e[k][j]) > bands[j] && 0.01 * static_cast<double>(k) < 4.0 - dwell + 1e-5)
          last = static_cast<int>(k);
      bool to_the_end = last >= 0;
      for (std::size_t k = static_cast<std::size_t>(std::max(last, 0)); to_the_end && k < e.size();
           ++k)
        to_the_end = std::abs(e[k][j]) > bands[j];
      const double expected = last < 0     ? 0.0
                              : to_the_end ? std::numeric_limits<double>::infinity()
                                           : 0.01 * last + 0.01;
      if (std::isinf(expected))
        EXPECT_EQ(m[MetricId::ConvergenceTime][j], expected) << "series " << series << " x" << j;
      else
        EXPECT_NEAR(m[MetricId::ConvergenceTime][j], expected, 1e-12)
            << "series " << series << " x" << j;
    }
  }
}

TEST(Metrics, OneFiveSigmaSampleAtTheLastStepIsNotNeverConverged) {
  // A converged estimate with Gaussian error σ = σ_v and one 5σ sample at t = T: the trial
  // is converged (at the end of its initial transient), not censored.
  std::mt19937_64 random(11);
  std::normal_distribution<double> normal;
  const double sigma = 3e-3, dt = 0.01;
  MetricSettings settings = window(1.0);
  const sim::OutputMatrix C = sim::OutputMatrix::Identity(4, 4);
  const sim::State bands = convergence_bands(settings, C, sigma);
  EXPECT_EQ(bands, sim::State::Constant(5 * sigma));
  MetricsAccumulator accumulator(settings, dt, 10.0, bands);
  for (int k = 0; k <= 1000; ++k) {
    sim::State e = sim::State::Constant(k < 20 ? 1.0 : 0.0);
    if (k >= 20)
      for (int j = 0; j < 4; ++j) e[j] = std::clamp(sigma * normal(random), -4 * sigma, 4 * sigma);
    if (k == 1000) e[2] = 5.01 * sigma;
    accumulator.add(k * dt, sim::State::Zero(), -e);
  }
  const StateMetrics m = accumulator.result();
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(m[MetricId::ConvergenceTime][j], 0.2, 1e-12) << j;
}

TEST(Metrics, TheBandIsTheCasesPerStateNotTheEstimators) {
  // Angles only: the measured angles' band is k σ_v, the rates' k · rate_scale; it depends
  // on no estimator's error, so two estimators with the same error path get the same time
  // whatever their steady RMSE elsewhere.
  MetricSettings settings = window(1.0);
  sim::OutputMatrix C = sim::OutputMatrix::Zero(2, 4);
  C(0, 0) = C(1, 2) = 1;
  const sim::State bands = convergence_bands(settings, C, 3e-3);
  EXPECT_EQ(bands, sim::State(0.015, 5 * settings.rate_scale, 0.015, 5 * settings.rate_scale));
  settings.convergence_floor = 0.02;
  EXPECT_EQ(convergence_bands(settings, C, 3e-3),
            sim::State(0.02, 5 * settings.rate_scale, 0.02, 5 * settings.rate_scale));
  // The same excursion path, one estimator with a large steady error on another state.
  MetricsAccumulator a(window(1.0), 0.01, 4.0, bands), b(window(1.0), 0.01, 4.0, bands);
  for (int k = 0; k <= 400; ++k) {
    const double e0 = k < 50 ? 0.5 : 0.001;
    a.add(k * 0.01, sim::State::Zero(), -sim::State(e0, 0, 0, 0));
    b.add(k * 0.01, sim::State::Zero(), -sim::State(e0, 0.2, 0, 0));
  }
  EXPECT_EQ(a.result()[MetricId::ConvergenceTime][0], b.result()[MetricId::ConvergenceTime][0]);
  EXPECT_NEAR(a.result()[MetricId::ConvergenceTime][0], 0.5, 1e-12);
}

TEST(Metrics, PerfectEstimateAndConstantState) {
  MetricsAccumulator accumulator(window(0), 1.0, 9.0, kBands);
  for (int k = 0; k < 10; ++k)
    accumulator.add(k, sim::State(1, k, 2, k * k), sim::State(1, k, 2, k * k));
  const StateMetrics m = accumulator.result();
  EXPECT_EQ(m[MetricId::Rmse][1], 0.0);
  EXPECT_EQ(m[MetricId::SteadyRmse][1], 0.0);
  EXPECT_EQ(m[MetricId::ConvergenceTime][1], 0.0);
  EXPECT_EQ(m[MetricId::R2][1], 1.0);
  EXPECT_TRUE(std::isnan(m[MetricId::Nrmse][0]));  // constant state: range 0, NRMSE undefined
  EXPECT_TRUE(std::isnan(m[MetricId::R2][0]));
}

}  // namespace
}  // namespace hinfmc::study
