// Whole-chain properties of a trial: certified decay, the L2 gain bound, replay, divergence.
#include "hinfmc/model/trial.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "hinfmc/config/config.hpp"
#include "hinfmc/model/design.hpp"

namespace hinfmc::study {
namespace {

using hinfmc::vocabulary::EstimatorId;
using hinfmc::vocabulary::MetricId;

/// An exact-model setup: payload fixed at the nominal value (the plant's vertices are then
/// the nominal ones, bit for bit), no ΔA, no noise.
TrialSetup exact_setup(const Config& config, const DesignedObserver& observer, double dt,
                       double duration) {
  Scenario scenario = paper_scenario(1);
  scenario.dt = dt;
  scenario.duration = duration;
  TrialSetup setup = make_trial_setup(config, scenario, PlantKind::Nlpv, observer);
  setup.scenario.process_noise = 0;
  setup.scenario.measurement_noise = 0;
  setup.uncertainty.payload = UncertaintyModel::Payload::Fixed;
  setup.uncertainty.payload_mean = config.arm.payload;
  setup.uncertainty.delta_a_bound = 0;
  // The plant is stepped by the observer's own scheme, so the error obeys exactly the
  // Euler-discretized error dynamics (no discretization mismatch acting as a disturbance).
  setup.nlpv_integrator = sim::PlantIntegrator::Euler;
  return setup;
}

TEST(Trial, ErrorDecaysAtLeastAtTheCertifiedRate) {
  // Bounded-real design with decay rate α = 8/s: V(e) = eᵀPe satisfies V̇ ≤ −2αV without
  // disturbances, so V(t) ≤ V(0)e^{−2αt}. Simulated with Δt = 10⁻⁴ so that the Euler
  // observer follows the continuous-time error dynamics the LMI certifies. Checked until the
  // error reaches 1e-12 of its start (beyond that, rounding is all that is left).
  Config config = default_config();
  config.synthesis.alpha = 8.0;
  const DesignedObserver observer = design_observer(config, Measurement::Full, 0.5);
  ASSERT_TRUE(observer.result.certified());
  const Eigen::MatrixXd P = observer.result.P;
  config.synthesis.dt = 1e-4;
  TrialSetup setup = exact_setup(config, observer, 1e-4, 2.0);
  TrialWorkspace workspace{sim::Arm(config.arm)};
  double V0 = -1, worst_ratio = 0;
  run_trial(setup, 7, 0, workspace, [&](const Sample& s) {
    const Eigen::Vector4d e = s.x - *s.estimates[hinfmc::vocabulary::index_of(EstimatorId::Hinf)];
    const double V = e.dot(P * e);
    if (V0 < 0) V0 = V;
    if (V < 1e-24 * V0) return;
    worst_ratio = std::max(worst_ratio, V / (V0 * std::exp(-2 * 8.0 * s.t)));
  });
  EXPECT_GT(V0, 0);
  EXPECT_LE(worst_ratio, 1.0 + 1e-3);
  std::printf("max V(t) / (V(0) e^{-2 alpha t}) = %.6f\n", worst_ratio);
}

TEST(Trial, EmpiricalL2GainDoesNotExceedTheCertifiedGamma) {
  Config config = default_config();
  const DesignedObserver observer = design_observer(config, Measurement::Full, 0.5);
  ASSERT_TRUE(observer.result.certified());
  config.synthesis.dt = 1e-3;
  Scenario scenario = paper_scenario(1);
  scenario.dt = 1e-3;
  scenario.x_hat0 = scenario.x0;  // e(0) = 0
  for (PlantKind plant : {PlantKind::Nlpv}) {
    TrialSetup setup = make_trial_setup(config, scenario, plant, observer);
    TrialWorkspace workspace{sim::Arm(config.arm)};
    for (std::uint64_t trial = 0; trial < 3; ++trial) {
      const TrialResult result = run_trial(setup, 11, trial, workspace);
      ASSERT_TRUE(std::isfinite(result.l2_gain));
      EXPECT_GT(result.l2_gain, 0);
      EXPECT_LE(result.l2_gain, observer.gamma) << "trial " << trial;
      std::printf("trial %d: empirical L2 gain %.4f <= gamma %.4f\n", static_cast<int>(trial),
                  result.l2_gain, observer.gamma);
    }
  }
}

TEST(Trial, SameSeedReplaysBitForBitOnAFreshWorkspace) {
  const Config config = default_config();
  const DesignedObserver observer = design_observer(config, Measurement::Full, 0.5);
  for (PlantKind plant : {PlantKind::Nlpv, PlantKind::Multibody}) {
    TrialSetup setup = make_trial_setup(config, paper_scenario(2), plant, observer);
    setup.scenario.duration = 2.0;
    TrialWorkspace first{sim::Arm(config.arm)}, second{sim::Arm(config.arm)};
    const TrialResult a = run_trial(setup, 5, 3, first);
    run_trial(setup, 5, 4, second);  // a different trial in between on the other workspace
    const TrialResult b = run_trial(setup, 5, 3, second);
    EXPECT_EQ(a.payload, b.payload);
    ASSERT_EQ(a.outcomes.size(), b.outcomes.size());
    for (std::size_t i = 0; i < a.outcomes.size(); ++i)
      EXPECT_EQ(
          0, std::memcmp(a.outcomes[i].metrics.values.data(), b.outcomes[i].metrics.values.data(),
                         sizeof a.outcomes[i].metrics.values));
    const TrialResult c = run_trial(setup, 6, 3, first);
    EXPECT_NE(a.payload, c.payload);
  }
}

TEST(Trial, DivergingEstimatorIsMarkedWithTimeAndTheTrialCompletes) {
  // Gains that make the Euler observer unstable (far outside the disk) must diverge.
  const Config config = default_config();
  DesignedObserver observer = design_observer(config, Measurement::Full, 0.5);
  observer.L1 = sim::GainMatrix::Identity(4, 4) * 500.0;  // I − Δt·L has eigenvalue −4
  observer.L2 = observer.L1;
  TrialSetup setup = make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, observer);
  TrialWorkspace workspace{sim::Arm(config.arm)};
  int samples = 0;
  const TrialResult result = run_trial(setup, 1, 0, workspace, [&](const Sample&) { ++samples; });
  const EstimatorOutcome& hinf = *result.outcome(EstimatorId::Hinf);
  const EstimatorOutcome& ekf = *result.outcome(EstimatorId::Ekf);
  EXPECT_TRUE(hinf.diverged);
  EXPECT_GT(hinf.diverged_at, 0);
  EXPECT_LT(hinf.diverged_at, 1.0);
  EXPECT_TRUE(std::isnan(hinf.metrics[MetricId::Rmse][0]));
  EXPECT_FALSE(ekf.diverged);
  EXPECT_TRUE(std::isfinite(ekf.metrics[MetricId::Rmse][0]));
  EXPECT_EQ(samples, setup.scenario.steps() + 1);
}

TEST(Trial, TheSteadyStateWindowDropsTheTransientAndNothingElse) {
  const Config config = default_config();
  const DesignedObserver observer = design_observer(config, Measurement::Full, 0.5);
  TrialSetup setup = make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, observer);
  TrialWorkspace workspace{sim::Arm(config.arm)};
  setup.metrics.steady_from = 0;
  const TrialResult all = run_trial(setup, 2, 0, workspace);
  setup.metrics.steady_from = 1.0;
  const TrialResult late = run_trial(setup, 2, 0, workspace);
  EXPECT_EQ(all.samples, 1001);
  EXPECT_EQ(late.samples, 1001);
  const StateMetrics& a = all.outcome(EstimatorId::Hinf)->metrics;
  const StateMetrics& b = late.outcome(EstimatorId::Hinf)->metrics;
  // From T_s = 0 the steady RMSE is the full-horizon one; the initial error x̂₀ − x₀ = 1 is
  // transient, so dropping the first second lowers it. The full-horizon RMSE is unchanged.
  EXPECT_EQ(a[MetricId::SteadyRmse][0], a[MetricId::Rmse][0]);
  EXPECT_LT(b[MetricId::SteadyRmse][0], a[MetricId::SteadyRmse][0]);
  EXPECT_EQ(b[MetricId::Rmse][0], a[MetricId::Rmse][0]);
  EXPECT_GE(a[MetricId::PeakError][0], 1.0 - 1e-12);  // the initial error itself
  EXPECT_LT(b[MetricId::PeakError][0], a[MetricId::PeakError][0]);
}

}  // namespace
}  // namespace hinfmc::study
