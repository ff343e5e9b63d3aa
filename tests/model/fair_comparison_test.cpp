// Whether the comparison is fair to the filters: the default EKF does not diverge where the
// paper's does, the campaign's EKF is the Kalman filter where it should be (its error
// matches the Riccati solution), the direct baseline's error is the measurement noise, and
// tuned noise is chosen on trials of its own, by its documented rule, reproducibly.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "hinfmc/config/config.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/model/calibration.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/trial.hpp"
#include "hinfmc/statistics/statistics.hpp"
#include "tests/support/riccati.hpp"

namespace hinfmc::study {
namespace {

using hinfmc::testing::a_posteriori;
using hinfmc::testing::a_priori_dare;
using hinfmc::vocabulary::EstimatorId;
using hinfmc::vocabulary::MetricId;

struct DivergenceCount {
  int diverged = 0;
  double first_at = std::numeric_limits<double>::infinity();  ///< s, earliest divergence
  double last_at = 0;                                         ///< s, latest divergence
  double worst_rate_rmse = 0;  ///< rad/s, largest RMSE of θ̇1, θ̇2 among non-diverged trials
  double mean_rate_rmse = 0;   ///< rad/s, their mean over non-diverged trials
};

/// Runs trials 0..trials−1 of `setup` (which must run the EKF) and counts its divergences.
DivergenceCount count_ekf_divergences(const TrialSetup& setup, std::uint64_t seed, int trials) {
  TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
  DivergenceCount count;
  for (int i = 0; i < trials; ++i) {
    const TrialResult result = run_trial(setup, seed, static_cast<std::uint64_t>(i), workspace);
    const EstimatorOutcome* ekf = result.outcome(EstimatorId::Ekf);
    EXPECT_NE(ekf, nullptr);
    if (ekf && ekf->diverged) {
      ++count.diverged;
      count.first_at = std::min(count.first_at, ekf->diverged_at);
      count.last_at = std::max(count.last_at, ekf->diverged_at);
    } else if (ekf) {
      for (int j : {1, 3}) {
        const double rmse = ekf->metrics[MetricId::Rmse][j];
        count.worst_rate_rmse = std::max(count.worst_rate_rmse, rmse);
        count.mean_rate_rmse += rmse;
      }
    }
  }
  if (count.diverged < trials) count.mean_rate_rmse /= 2 * (trials - count.diverged);
  return count;
}

TEST(FairComparison, DiscreteEkfWithAnglesOnlyNeverDivergesWhereThePapersEkfDoes) {
  // Angles-only measurement with the matched noise: the discrete EKF (a congruence
  // covariance step and the Joseph update) keeps P a covariance and must track every trial.
  // The paper's continuous-discrete EKF with the same noise put into its Euler covariance
  // step, P + Δt(FP + PFᵀ + qI) with q = Q_d/Δt, loses positive semidefiniteness within a few
  // steps (DESIGN.md §11) — with a clip far above the divergence threshold, so that the clip
  // cannot hide it, it diverges in most trials.
  Config config = default_config();
  config.synthesis.measurement = Measurement::Angles;  // the H∞ design may be infeasible:
  config.campaign.estimators = {EstimatorId::Ekf};     // the EKF alone needs no gains
  const DesignedObserver vertices = vertices_only(config);
  const int trials = 100;
  struct Case {
    PlantKind plant;
    int scenario;
  };
  for (const Case& c :
       {Case{PlantKind::Nlpv, 1}, Case{PlantKind::Nlpv, 2}, Case{PlantKind::Multibody, 1}}) {
    const TrialSetup setup =
        make_trial_setup(config, paper_scenario(c.scenario), c.plant, vertices);
    const std::string where = to_string(c.plant) + " paper-" + std::to_string(c.scenario);
    ASSERT_EQ(setup.scenario.measurement, Measurement::Angles);
    ASSERT_EQ(setup.plan<EkfPlan>().variant, EkfVariant::Discrete);
    ASSERT_EQ(setup.estimators, std::vector<EstimatorId>{EstimatorId::Ekf});
    const double q_d = std::pow(setup.scenario.dt * setup.scenario.process_noise, 2);
    ASSERT_DOUBLE_EQ(setup.plan<EkfPlan>().options.noise.q_d, q_d);  // matched noise, 2.5e-9
    ASSERT_DOUBLE_EQ(setup.plan<EkfPlan>().options.noise.r, 9e-6);
    const DivergenceCount discrete = count_ekf_divergences(setup, config.campaign.seed, trials);
    EXPECT_EQ(discrete.diverged, 0) << where;
    std::printf(
        "%s, discrete EKF, angles, matched noise: %d of %d trials diverged (rate RMSE: mean "
        "%.3f, worst %.3f rad/s)\n",
        where.c_str(), discrete.diverged, trials, discrete.mean_rate_rmse,
        discrete.worst_rate_rmse);
  }

  TrialSetup paper = make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, vertices);
  paper.plan<EkfPlan>().variant = EkfVariant::Paper;
  paper.plan<EkfPlan>().paper.q = 2.5e-9 / paper.scenario.dt;  // the matched Q_d as a rate
  paper.plan<EkfPlan>().paper.r = 9e-6;
  paper.plan<EkfPlan>().paper.clip =
      1e6;  // above the divergence threshold 1e3: the clip hides nothing
  ASSERT_GT(paper.plan<EkfPlan>().paper.clip, paper.divergence_threshold);
  const DivergenceCount euler = count_ekf_divergences(paper, config.campaign.seed, trials);
  EXPECT_GE(euler.diverged, trials / 2);
  EXPECT_LE(euler.last_at, 0.1);  // "within a few steps" (DESIGN.md §11)
  std::printf(
      "nlpv paper-1, paper's EKF, angles, matched noise, clip 1e6: %d of %d trials diverged "
      "(at t = %.2f .. %.2f s)\n",
      euler.diverged, trials, euler.first_at, euler.last_at);

  // With the paper's own clip |x̂| <= π no estimate can pass the threshold 1e3, so the same
  // filter is never reported as diverged — yet it has failed all the same: its rate estimates
  // sit at the clip ±π, far from the truth, where the discrete EKF tracks the rates.
  paper.plan<EkfPlan>().paper.clip = 3.14159265358979323846;
  const DivergenceCount clipped = count_ekf_divergences(paper, config.campaign.seed, trials);
  const TrialSetup discrete =
      make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, vertices);
  const DivergenceCount tracked = count_ekf_divergences(discrete, config.campaign.seed, trials);
  EXPECT_EQ(clipped.diverged, 0);
  EXPECT_GT(clipped.mean_rate_rmse, 10 * tracked.mean_rate_rmse);
  std::printf(
      "the same with the paper's clip pi: %d of %d trials diverged, but rate RMSE mean %.3f "
      "(worst %.3f) rad/s against the discrete EKF's %.3f (worst %.3f) rad/s\n",
      clipped.diverged, trials, clipped.mean_rate_rmse, clipped.worst_rate_rmse,
      tracked.mean_rate_rmse, tracked.worst_rate_rmse);
}

TEST(FairComparison, LinearGaussianCampaignErrorMatchesTheRiccatiSolution) {
  // A campaign case in which the nlpv plant is exactly the filter's model: Φ(x) = 0, ρ ≡ 0
  // (A(ρ) = A1), the nominal payload and no ΔA or link perturbation (true vertices = nominal,
  // bit for bit), integrated by forward Euler with ω held over the step:
  //   x_{k+1} = (I + ΔtA1)x_k + ΔtBu_k + Δt ω_k,   y_k = Cx_k + v_k.
  // The discrete EKF with matched noise (Q_d = (Δtσ_ω)² I, R = σ_v² I) is then the Kalman
  // filter, and after the transient (burn-in 5 s) its error covariance is the a posteriori
  // Riccati solution P∞. Its RMSE² per trial is a time average of correlated samples, but the
  // trials are independent: the 95 % CI over trials of the mean RMSE²_j must contain P∞_jj.
  Config config = default_config();
  config.synthesis.measurement = Measurement::Angles;
  config.campaign.estimators = {EstimatorId::Ekf};
  config.nlpv_integrator = sim::PlantIntegrator::Euler;
  config.uncertainty.payload = UncertaintyModel::Payload::Fixed;
  config.uncertainty.payload_mean = config.arm.payload;
  config.uncertainty.delta_a_bound = 0;
  config.uncertainty.link_mass_percent = 0;
  config.uncertainty.link_length_percent = 0;
  Scenario scenario = paper_scenario(1);
  scenario.name = "linear-gaussian";
  scenario.phi_gain = 0;
  scenario.schedule = ScheduleKind::Constant;
  scenario.rho_offset = 0;
  config.metrics.steady_from = 5.0;
  scenario.measurement = Measurement::Angles;
  const TrialSetup setup =
      make_trial_setup(config, scenario, PlantKind::Nlpv, vertices_only(config));

  // The setup is the one described above.
  const double dt = setup.scenario.dt;
  ASSERT_EQ(setup.A1, nominal_vertices(config)[0]);
  ASSERT_EQ(setup.nominal_model().phi_gain, 0.0);
  ASSERT_EQ(setup.nominal_model().A(setup.scenario.rho(3.7)), setup.A1);
  ASSERT_EQ(setup.scenario.measurement, Measurement::Angles);
  ASSERT_EQ(setup.nlpv_integrator, sim::PlantIntegrator::Euler);
  ASSERT_EQ(setup.plan<EkfPlan>().variant, EkfVariant::Discrete);
  ASSERT_DOUBLE_EQ(setup.plan<EkfPlan>().options.noise.q_d,
                   std::pow(dt * setup.scenario.process_noise, 2));
  ASSERT_DOUBLE_EQ(setup.plan<EkfPlan>().options.noise.r,
                   std::pow(setup.scenario.measurement_noise, 2));
  const sim::StateMatrix Phi = sim::StateMatrix::Identity() + dt * setup.A1;
  const Eigen::VectorXcd modes = Eigen::EigenSolver<sim::StateMatrix>(Phi).eigenvalues();
  std::printf("|eig(I + dt A1)| = %.6f %.6f %.6f %.6f\n", std::abs(modes[0]), std::abs(modes[1]),
              std::abs(modes[2]), std::abs(modes[3]));

  // And the plant is that model: the one-step residual x_{k+1} − (I + ΔtA1)x_k − ΔtBu_k is
  // the process noise Δtω_k, zero without noise and of variance (Δtσ_ω)² with it.
  TrialWorkspace workspace{sim::Arm(config.arm)};
  for (bool noisy : {false, true}) {
    TrialSetup probe = setup;
    if (!noisy) probe.scenario.process_noise = 0;
    sim::State previous = sim::State::Zero();
    double previous_t = -1, largest = 0, sum_squares = 0;
    int count = 0;
    run_trial(probe, 3, 0, workspace, [&](const Sample& s) {
      if (previous_t >= 0) {
        const sim::State model_step =
            previous +
            dt * (setup.A1 * previous + setup.scenario.B * setup.scenario.input(previous_t));
        const sim::State residual = s.x - model_step;
        largest = std::max(largest, residual.cwiseAbs().maxCoeff());
        sum_squares += residual.squaredNorm();
        count += sim::kStates;
      }
      previous = s.x;
      previous_t = s.t;
    });
    if (noisy) {
      const double variance = sum_squares / count;
      EXPECT_NEAR(variance / setup.plan<EkfPlan>().options.noise.q_d, 1.0, 0.1);
      std::printf("plant residual variance %.4e vs (dt sigma_w)^2 = %.4e\n", variance,
                  setup.plan<EkfPlan>().options.noise.q_d);
    } else {
      EXPECT_LE(largest, 1e-14);
    }
  }

  const sim::OutputMatrix C = output_matrix(Measurement::Angles);
  const Eigen::MatrixXd Q =
      setup.plan<EkfPlan>().options.noise.q_d * Eigen::MatrixXd::Identity(4, 4);
  const Eigen::MatrixXd R = setup.plan<EkfPlan>().options.noise.r * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd Cd = C;
  const Eigen::MatrixXd X = a_priori_dare(Phi, Cd, Q, R);
  const Eigen::MatrixXd P_inf = a_posteriori(X, Cd, R);
  ASSERT_LE((Eigen::MatrixXd(Phi) * P_inf * Phi.transpose() + Q - X).norm(), 1e-13 * X.norm());

  const int trials = 200;
  std::vector<std::vector<double>> mse(sim::kStates);
  int diverged = 0;
  for (int i = 0; i < trials; ++i) {
    const TrialResult result =
        run_trial(setup, config.campaign.seed, static_cast<std::uint64_t>(i), workspace);
    const EstimatorOutcome& ekf = *result.outcome(EstimatorId::Ekf);
    if (ekf.diverged) {
      ++diverged;
      continue;
    }
    for (int j = 0; j < sim::kStates; ++j)
      mse[j].push_back(std::pow(ekf.metrics[MetricId::SteadyRmse][j], 2));
  }
  EXPECT_EQ(diverged, 0);
  for (int j = 0; j < sim::kStates; ++j) {
    const statistics::Summary s = statistics::summarize(mse[j]);
    EXPECT_NEAR(s.mean, P_inf(j, j), s.ci95) << "state " << j;
    std::printf(
        "state %d: mean RMSE^2 = %.5e +- %.2e (95%% CI, %lld trials), P_inf = %.5e, "
        "(mean - P_inf) / ci95 = %+.2f\n",
        j, s.mean, s.ci95, static_cast<long long>(s.n), P_inf(j, j),
        (s.mean - P_inf(j, j)) / s.ci95);
  }
}

TEST(FairComparison, DirectBaselineErrorIsTheMeasurementNoiseWithFullMeasurement) {
  // With C = I the direct estimate is y_k = x_k + v_k, so its error is v_k exactly: x̂ = y
  // bit for bit after the prior, and RMSE²_j is a mean of v² with E = σ_v² = 9e-6 on any
  // plant. The 95 % CI over the independent trials must contain σ_v². (The measurement noise
  // stream is the same for both plants, so their numbers coincide: what the multibody case
  // adds is that nothing of that plant reaches the baseline's error.)
  Config config = default_config();
  config.synthesis.measurement = Measurement::Full;
  config.campaign.estimators = {EstimatorId::Direct};
  config.metrics.steady_from = 0.5;
  Scenario scenario = paper_scenario(1);
  const double sigma2 = scenario.measurement_noise * scenario.measurement_noise;
  const int trials = 100;
  for (PlantKind plant : {PlantKind::Nlpv, PlantKind::Multibody}) {
    const TrialSetup setup = make_trial_setup(config, scenario, plant, vertices_only(config));
    TrialWorkspace workspace{sim::Arm(config.arm)};
    const std::size_t direct = vocabulary::index_of(EstimatorId::Direct);
    int samples = 0, equal = 0;
    run_trial(setup, config.campaign.seed, 0, workspace, [&](const Sample& s) {
      if (s.t == 0) return;  // x̂_0 is the prior
      ++samples;
      if (*s.estimates[direct] == sim::State(s.y)) ++equal;
    });
    EXPECT_EQ(equal, samples);

    std::vector<std::vector<double>> mse(sim::kStates);
    for (int i = 0; i < trials; ++i) {
      const TrialResult result =
          run_trial(setup, config.campaign.seed, static_cast<std::uint64_t>(i), workspace);
      const EstimatorOutcome& outcome = *result.outcome(EstimatorId::Direct);
      ASSERT_FALSE(outcome.diverged);
      for (int j = 0; j < sim::kStates; ++j)
        mse[j].push_back(std::pow(outcome.metrics[MetricId::SteadyRmse][j], 2));
    }
    for (int j = 0; j < sim::kStates; ++j) {
      const statistics::Summary s = statistics::summarize(mse[j]);
      EXPECT_NEAR(s.mean, sigma2, s.ci95) << to_string(plant) << ", state " << j;
      std::printf(
          "%s state %d: mean RMSE^2 = %.5e +- %.2e, sigma_v^2 = %.1e, (mean - sigma_v^2) "
          "/ ci95 = %+.2f\n",
          to_string(plant).c_str(), j, s.mean, s.ci95, sigma2, (s.mean - sigma2) / s.ci95);
    }
  }
}

TEST(FairComparison, TunedNoiseIsChosenOnItsOwnTrialsByTheDocumentedRuleReproducibly) {
  // Calibration trials start at index 2^62; a campaign's indices are < kMaxTrials.
  static_assert(kCalibrationFirstIndex > static_cast<std::uint64_t>(kMaxTrials));
  EXPECT_GT(kCalibrationFirstIndex, static_cast<std::uint64_t>(kMaxTrials));

  Config config = default_config();
  config.settings<EkfSettings>().filter.noise = NoiseModel::Tuned;
  config.campaign.estimators = {EstimatorId::Ekf};
  ASSERT_TRUE(needs_calibration(config));
  const DesignedObserver vertices = vertices_only(config);
  TrialSetup setup = make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, vertices);
  ASSERT_TRUE(std::isnan(setup.plan<EkfPlan>().options.noise.q_d));  // nothing runs untuned

  Calibrator calibrator(config);
  const CalibrationOutcome outcome = calibrator.calibrate(setup, 0.5);
  const nlohmann::json& ekf = outcome.record.at("ekf");
  EXPECT_EQ(outcome.record.at("first_trial_index").get<std::uint64_t>(), kCalibrationFirstIndex);
  const double chosen = ekf.at("chosen").at("q_d").get<double>();
  const double chosen_criterion = ekf.at("chosen").at("criterion").get<double>();

  // The choice is a grid value, and its criterion the smallest of the non-diverged ones.
  const std::vector<double> grid = config.calibration.q_grid();
  EXPECT_NE(std::find(grid.begin(), grid.end(), chosen), grid.end());
  ASSERT_EQ(ekf.at("candidates").size(), grid.size());
  double smallest = std::numeric_limits<double>::infinity();
  int survivors = 0;
  for (const nlohmann::json& candidate : ekf.at("candidates")) {
    if (candidate.at("diverged").get<bool>()) continue;
    ++survivors;
    smallest = std::min(smallest, candidate.at("criterion").get<double>());
  }
  ASSERT_GT(survivors, 0);
  EXPECT_EQ(chosen_criterion, smallest);
  EXPECT_EQ(setup.plan<EkfPlan>().options.noise.q_d, chosen);
  EXPECT_EQ(setup.plan<EkfPlan>().paper.q, chosen / setup.scenario.dt);

  // The criterion is what the rule says, recomputed from ordinary trials of the calibrated
  // setup on the calibration indices: mean over trials of Σ_j RMSE²_j from t = `from`.
  TrialSetup check = setup;
  check.metrics.steady_from = config.calibration.from;
  TrialWorkspace workspace{sim::Arm(config.arm)};
  double sum = 0;
  for (std::int64_t i = 0; i < config.calibration.trials; ++i) {
    const TrialResult result =
        run_trial(check, config.campaign.seed,
                  kCalibrationFirstIndex + static_cast<std::uint64_t>(i), workspace);
    for (double rmse : result.outcome(EstimatorId::Ekf)->metrics[MetricId::SteadyRmse])
      sum += rmse * rmse;
  }
  EXPECT_NEAR(sum / config.calibration.trials, chosen_criterion, 1e-12 * chosen_criterion);

  // Deterministic: a fresh calibration of a fresh setup makes the identical choice and record.
  TrialSetup again = make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, vertices);
  const CalibrationOutcome repeated = Calibrator(config).calibrate(again, 0.5);
  EXPECT_EQ(repeated.record, outcome.record);
  EXPECT_EQ(again.plan<EkfPlan>().options.noise.q_d, setup.plan<EkfPlan>().options.noise.q_d);
  std::printf("tuned q_d = %.3e (criterion %.6e; %d of %zu grid values survived)\n", chosen,
              chosen_criterion, survivors, grid.size());
}

TEST(CurrentFormBound, IsTightOnADiagonalSystemAndAddsTheLipschitzTerm) {
  // Diagonal A_i, L_i and C = I: M(ρ) = (I − ΔtL(ρ))(I + ΔtA(ρ)) is diagonal, so in P = I (and
  // in any diagonal Lyapunov norm) ‖M(ρ)‖ = max_j |m_j(ρ)|, known exactly on a dense sweep.
  const double dt = 0.01;
  const Eigen::Vector4d a1(-1, -2, 0.5, -4), a2(-3, 1, -2, -0.5);
  const Eigen::Vector4d l1(40, 90, 150, 20), l2(70, 30, 110, 60);
  const std::vector<Eigen::MatrixXd> A{a1.asDiagonal().toDenseMatrix(),
                                       a2.asDiagonal().toDenseMatrix()};
  const std::vector<Eigen::MatrixXd> L{l1.asDiagonal().toDenseMatrix(),
                                       l2.asDiagonal().toDenseMatrix()};
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(4, 4);
  double exact = 0, G = 0;
  for (int k = 0; k <= 100000; ++k) {
    const double rho = k / 100000.0;
    const Eigen::Vector4d m =
        ((Eigen::Vector4d::Ones() - dt * ((1 - rho) * l1 + rho * l2)).array() *
         (Eigen::Vector4d::Ones() + dt * ((1 - rho) * a1 + rho * a2)).array());
    exact = std::max(exact, m.cwiseAbs().maxCoeff());
  }
  for (const Eigen::MatrixXd& Li : L) G = std::max(G, (I - dt * Li).cwiseAbs().maxCoeff());
  const CurrentFormBound linear = current_form_bound(A, I, L, I, dt, 0.0);
  EXPECT_GE(linear.value, exact);
  EXPECT_LE(linear.value, exact + 2e-3) << linear.norm;  // the grid's remainder is ~1e-3
  // With ‖δ‖ <= L_f‖e‖ in a norm of condition 1 the factor grows by Δt·L_f·max‖G‖.
  const CurrentFormBound nonlinear = current_form_bound(A, I, L, I, dt, 0.5);
  EXPECT_GE(nonlinear.value, exact + dt * 0.5 * G - 1e-12);
  EXPECT_LE(nonlinear.value, linear.value + dt * 0.5 * G + 1e-12);
}

TEST(CurrentFormBound, NeverBelowTheSpectralRadiusOfAnyFrozenErrorMap) {
  // Any norm bound of M(ρ) is >= its spectral radius; checked on the default design.
  const Config config = default_config();
  const DesignedObserver designed = design_observer(config, Measurement::Full, 0.5);
  const synthesis::SynthesisProblem& problem = designed.result.problem;
  const double dt = config.synthesis.dt;
  const CurrentFormBound bound =
      current_form_bound(problem.A, problem.C, designed.result.gains(), designed.result.P, dt, 0.0);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(4, 4);
  double radius = 0;
  for (int k = 0; k <= 1000; ++k) {
    const double rho = k / 1000.0;
    const Eigen::MatrixXd Lr =
        (1 - rho) * designed.result.gains()[0] + rho * designed.result.gains()[1];
    const Eigen::MatrixXd Ar = (1 - rho) * problem.A[0] + rho * problem.A[1];
    const Eigen::MatrixXd M = (I - dt * Lr * problem.C) * (I + dt * Ar);
    radius = std::max(radius,
                      Eigen::EigenSolver<Eigen::MatrixXd>(M).eigenvalues().cwiseAbs().maxCoeff());
  }
  EXPECT_GE(bound.value, radius);
  EXPECT_LT(radius, 1.0);
  std::printf("default design: spectral radius %.4f, linear bound %.4f (%s), with L_f %.4f\n",
              radius, bound.value, bound.norm.c_str(), designed.current_form_bound);
}

}  // namespace
}  // namespace hinfmc::study
