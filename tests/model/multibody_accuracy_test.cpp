// The default multibody integrator against a tight reference, on the study's own numbers
// (issue 15): every metric of every estimator on 20 seeded trials of paper-1 and paper-2
// with rk4 (one step per sample) agrees with RK-Merson at accuracy 10⁻¹⁰ to 10⁻⁵ relative,
// and so does the empirical L2 gain on 5 trials started at the true state. The same check
// of the setting before it (RK-Merson at 10⁻⁶) is printed beside it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hinfmc/config/config.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/trial.hpp"

namespace hinfmc::study {
namespace {

using vocabulary::MetricId;

struct Agreement {
  double worst = 0;            ///< largest relative difference of a continuous metric
  const char* where = "";      ///< its metric
  double worst_r2_itself = 0;  ///< R²'s difference relative to R² itself (see below)
  int convergence_flips = 0;   ///< convergence times that differ (a sample-grid threshold)
  int compared = 0;
};

/// Every metric of `trial` against `reference`, relative to the reference's magnitude.
void compare(const TrialResult& trial, const TrialResult& reference, Agreement& agreement) {
  ASSERT_EQ(trial.outcomes.size(), reference.outcomes.size());
  for (std::size_t e = 0; e < trial.outcomes.size(); ++e) {
    const EstimatorOutcome& a = trial.outcomes[e];
    const EstimatorOutcome& b = reference.outcomes[e];
    ASSERT_EQ(a.diverged, b.diverged) << "estimator " << e << " trial " << trial.index;
    if (a.diverged) continue;
    for (const vocabulary::MetricInfo& metric : vocabulary::kMetrics) {
      for (int j = 0; j < sim::kStates; ++j) {
        const double x = a.metrics[metric.id][j], y = b.metrics[metric.id][j];
        if (metric.id == MetricId::ConvergenceTime) {
          agreement.convergence_flips += x != y;
          continue;
        }
        if (!std::isfinite(y)) {  // e.g. R² of a state that does not move
          EXPECT_EQ(std::isfinite(x), false) << metric.name;
          continue;
        }
        // R² = 1 − SSE/SST crosses zero, where a difference relative to R² itself is
        // unbounded for any integrator; it is compared as the unexplained fraction
        // 1 − R² = SSE/SST, which is stricter wherever R² > 1/2 (a good estimate).
        const bool r2 = metric.id == MetricId::R2;
        const double scale = r2 ? std::abs(1 - y) : std::abs(y);
        const double relative = std::abs(x - y) / std::max(scale, 1e-300);
        if (r2)
          agreement.worst_r2_itself =
              std::max(agreement.worst_r2_itself, std::abs(x - y) / std::max(std::abs(y), 1e-300));
        ++agreement.compared;
        if (relative > agreement.worst) {
          agreement.worst = relative;
          agreement.where = metric.name;
        }
      }
    }
  }
}

TEST(MultibodyAccuracy, DefaultRk4MetricsAgreeWithRkMersonAt1e10On20Trials) {
  const Config config = default_config();
  ASSERT_EQ(config.multibody.integrator, sim::Integrator::RungeKutta4);
  ASSERT_EQ(config.multibody.steps_per_sample, 1);
  const DesignedObserver observer = design_observer(config, Measurement::Full, 0.5);
  ASSERT_TRUE(observer.result.certified());
  const sim::SimulationOptions reference{sim::Integrator::RungeKuttaMerson, 1e-10, 1};
  const sim::SimulationOptions before{sim::Integrator::RungeKuttaMerson, 1e-6, 1};
  for (const int paper : {1, 2}) {
    const TrialSetup setup =
        make_trial_setup(config, paper_scenario(paper), PlantKind::Multibody, observer);
    TrialSetup tight = setup, old = setup;
    tight.multibody = reference;
    old.multibody = before;
    Agreement now_agreement, before_agreement;
    TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
    for (std::uint64_t index = 0; index < 20; ++index) {
      const TrialResult truth = run_trial(tight, 2026, index, workspace);
      compare(run_trial(setup, 2026, index, workspace), truth, now_agreement);
      compare(run_trial(old, 2026, index, workspace), truth, before_agreement);
    }
    std::printf(
        "paper-%d, 20 trials, %d metric values: rk4 x1 worst relative %.2e (%s), %d convergence "
        "times differ, R2 relative to itself %.2e; rk-merson 1e-6 worst %.2e (%s), %d differ, "
        "R2 relative to itself %.2e\n",
        paper, now_agreement.compared, now_agreement.worst, now_agreement.where,
        now_agreement.convergence_flips, now_agreement.worst_r2_itself, before_agreement.worst,
        before_agreement.where, before_agreement.convergence_flips,
        before_agreement.worst_r2_itself);
    // The L2 gain (tracked when x̂₀ = x₀) goes through the plant's disturbance: M·a and the
    // operator q̈ at every sample.
    TrialOverride started_at_the_truth = sampled_override(setup, 2026, 0);
    started_at_the_truth.x_hat0 = setup.scenario.x0;
    double worst_l2 = 0;
    for (std::uint64_t index = 0; index < 5; ++index) {
      started_at_the_truth = sampled_override(setup, 2026, index);
      started_at_the_truth.x_hat0 = setup.scenario.x0;
      const double truth =
          run_trial(tight, 2026, index, workspace, nullptr, &started_at_the_truth).l2_gain;
      const double now =
          run_trial(setup, 2026, index, workspace, nullptr, &started_at_the_truth).l2_gain;
      ASSERT_TRUE(std::isfinite(truth) && truth > 0) << index;
      worst_l2 = std::max(worst_l2, std::abs(now - truth) / truth);
    }
    std::printf("paper-%d, 5 trials from x0: L2 gain worst relative %.2e\n", paper, worst_l2);
    EXPECT_LE(worst_l2, 1e-5) << "paper-" << paper;
    EXPECT_GT(now_agreement.compared, 20 * 4 * 5 * 3);  // most estimators and metrics compared
    EXPECT_LE(now_agreement.worst, 1e-5) << "paper-" << paper << ": " << now_agreement.where;
    EXPECT_EQ(now_agreement.convergence_flips, 0) << "paper-" << paper;
  }
}

}  // namespace
}  // namespace hinfmc::study
