// Streaming metrics against two-pass formulas computed here.
#include "study/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hinfmc::study {
namespace {

using hinfmc::vocabulary::MetricId;

TEST(Metrics, MatchTwoPassFormulas) {
  std::vector<sim::State> x, x_hat;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k;
    x.emplace_back(100 + std::sin(t), std::cos(3 * t), t * t, -2 + 0.1 * t);
    x_hat.emplace_back(100 + std::sin(t) + 0.01 * std::cos(7 * t), std::cos(3 * t) + 0.05,
                       t * t * 1.01, -2 + 0.1 * t - 0.02 * std::sin(t));
  }
  MetricsAccumulator accumulator;
  for (std::size_t k = 0; k < x.size(); ++k) accumulator.add(x[k], x_hat[k]);
  const StateMetrics m = accumulator.result();
  const double n = static_cast<double>(x.size());
  for (int j = 0; j < 4; ++j) {
    double sse = 0, mean = 0, lo = 1e300, hi = -1e300;
    for (std::size_t k = 0; k < x.size(); ++k) {
      sse += (x[k][j] - x_hat[k][j]) * (x[k][j] - x_hat[k][j]);
      mean += x[k][j] / n;
      lo = std::min(lo, x[k][j]);
      hi = std::max(hi, x[k][j]);
    }
    double sst = 0;
    for (const auto& xk : x) sst += (xk[j] - mean) * (xk[j] - mean);
    const double rmse = std::sqrt(sse / n);
    EXPECT_NEAR(m[MetricId::Rmse][j], rmse, 1e-14 * rmse);
    EXPECT_NEAR(m[MetricId::Nrmse][j], 100 * rmse / (hi - lo), 1e-12 * m[MetricId::Nrmse][j]);
    EXPECT_NEAR(m[MetricId::R2][j], 1 - sse / sst, 1e-12);
  }
}

TEST(Metrics, PerfectEstimateAndConstantState) {
  MetricsAccumulator accumulator;
  for (int k = 0; k < 10; ++k)
    accumulator.add(sim::State(1, k, 2, k * k), sim::State(1, k, 2, k * k));
  const StateMetrics m = accumulator.result();
  EXPECT_EQ(m[MetricId::Rmse][1], 0.0);
  EXPECT_EQ(m[MetricId::R2][1], 1.0);
  EXPECT_TRUE(std::isnan(m[MetricId::Nrmse][0]));  // constant state: range 0, NRMSE undefined
  EXPECT_TRUE(std::isnan(m[MetricId::R2][0]));
}

}  // namespace
}  // namespace hinfmc::study
