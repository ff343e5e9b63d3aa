// Whether the comparison is fair to the filters: the default EKF does not diverge where the
// paper's does, the campaign's EKF is the Kalman filter where it should be (its error
// matches the Riccati solution), the direct baseline's error is the measurement noise, and
// tuned noise is chosen on trials of its own, by its documented rule, reproducibly.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "hinfmc/config/config.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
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
    // Matched noise on the RK4 and multibody plants: ω held, through the rk4 step's Γ_k.
    ASSERT_EQ(setup.plan<EkfPlan>().options.prediction, sim::Prediction::Rk4);
    ASSERT_EQ(setup.plan<EkfPlan>().options.noise.q_d, 0.0);
    ASSERT_DOUBLE_EQ(setup.plan<EkfPlan>().options.noise.held_variance,
                     std::pow(setup.scenario.process_noise, 2));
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

/// Steady RMSE² per state of each trial, for the EKF and for direct.
struct LinearGaussianRun {
  std::vector<std::vector<double>> ekf_mse = std::vector<std::vector<double>>(sim::kStates);
  double beats_direct_everywhere = 0;  ///< share of trials where the EKF is better on every state
  int diverged = 0;
};

LinearGaussianRun run_linear_gaussian(const TrialSetup& setup, std::uint64_t seed, int trials,
                                      TrialWorkspace& workspace) {
  LinearGaussianRun run;
  int better = 0;
  for (int i = 0; i < trials; ++i) {
    const TrialResult result = run_trial(setup, seed, static_cast<std::uint64_t>(i), workspace);
    const EstimatorOutcome& ekf = *result.outcome(EstimatorId::Ekf);
    const EstimatorOutcome& direct = *result.outcome(EstimatorId::Direct);
    if (ekf.diverged) {
      ++run.diverged;
      continue;
    }
    bool everywhere = true;
    for (int j = 0; j < sim::kStates; ++j) {
      run.ekf_mse[j].push_back(std::pow(ekf.metrics[MetricId::SteadyRmse][j], 2));
      everywhere &= ekf.metrics[MetricId::SteadyRmse][j] < direct.metrics[MetricId::SteadyRmse][j];
    }
    better += everywhere;
  }
  run.beats_direct_everywhere = static_cast<double>(better) / trials;
  return run;
}

TEST(FairComparison, OnTheRk4PlantTheMatchedRk4EkfIsTheKalmanFilterAndBeatsTheMeasurement) {
  // The default RK4 nlpv plant on a linear-Gaussian case: Φ(x) = 0, ρ ≡ 0, the nominal payload,
  // no ΔA or link perturbation, ω held over the step on the rows the input drives (S), C = I.
  // One RK4 step of ẋ = A1x + Bu + Sω with u and ω held is exactly
  //   x_{k+1} = Φx_k + Γ(Bu_k + Sω_k),  Φ = Σ_{j≤4}(hA1)ʲ/j!,  Γ = h Σ_{j≤3}(hA1)ʲ/(j+1)!,
  // computed here from A1 alone (not by the code under test). The EKF with prediction = "rk4"
  // and matched noise (Q_k = σ_ω² ΓSSᵀΓᵀ) is then the Kalman filter of that model: the 95 % CI
  // over trials of its mean steady RMSE²_j must contain the a posteriori Riccati P∞_jj, and it
  // beats x̂ = y on every state in at least 95 % of the trials. With "exact" (e^{hA}, a model
  // of the plant with a 10⁻⁶ relative step error) it beats x̂ = y alike; with "euler"
  // (I + hA1: hA1 reaches 0.16) the gap is printed and asserted.
  for (const sim::InputModel input : {sim::InputModel::Paper, sim::InputModel::Torque}) {
    Config config = default_config();
    config.synthesis.measurement = Measurement::Full;
    config.campaign.estimators = {EstimatorId::Ekf, EstimatorId::Direct};
    config.uncertainty.payload = UncertaintyModel::Payload::Fixed;
    config.uncertainty.payload_mean = config.arm.payload;
    config.uncertainty.delta_a_bound = 0;
    config.uncertainty.link_mass_percent = 0;
    config.uncertainty.link_length_percent = 0;
    config.metrics.steady_from = 1.0;
    config.settings<EkfSettings>().filter.noise = NoiseModel::Matched;
    ASSERT_EQ(config.nlpv_integrator, sim::PlantIntegrator::RungeKutta4);
    Scenario scenario = paper_scenario(1);
    scenario.name = "linear-gaussian";
    scenario.input_model = input;
    if (input == sim::InputModel::Torque) scenario.B = sim::driven_input_rows(input, scenario.B);
    scenario.phi_gain = 0;
    scenario.schedule = ScheduleKind::Constant;
    scenario.rho_offset = 0;
    scenario.measurement = Measurement::Full;
    const char* name = input == sim::InputModel::Torque ? "torque" : "paper";

    const double h = scenario.dt;
    const sim::StateMatrix hA = h * nominal_vertices(config)[0];
    sim::StateMatrix Phi = sim::StateMatrix::Identity(), Gamma = sim::StateMatrix::Zero(),
                     power = sim::StateMatrix::Identity();
    double factorial = 1;
    for (int j = 1; j <= 4; ++j) {
      Gamma += h * power / (factorial * j);
      power = power * hA;
      factorial *= j;
      Phi += power / factorial;
    }
    const sim::StateMatrix S = sim::driven_rows(input, sim::State::Ones()).asDiagonal();
    const double sigma_w = scenario.process_noise, sigma_v = scenario.measurement_noise;
    const Eigen::MatrixXd Q = sigma_w * sigma_w * (Gamma * S) * (Gamma * S).transpose();
    const Eigen::MatrixXd R = sigma_v * sigma_v * Eigen::MatrixXd::Identity(4, 4);
    const Eigen::MatrixXd C = Eigen::MatrixXd::Identity(4, 4);
    const Eigen::MatrixXd X = a_priori_dare(Phi, C, Q, R);
    const Eigen::MatrixXd P_inf = a_posteriori(X, C, R);
    ASSERT_LE((Eigen::MatrixXd(Phi) * P_inf * Phi.transpose() + Q - X).norm(), 1e-13 * X.norm());

    TrialWorkspace workspace{sim::Arm(config.arm)};
    const int trials = 200;
    std::vector<double> rk4_mse(sim::kStates);
    for (const PredictionChoice prediction :
         {PredictionChoice::Rk4, PredictionChoice::Exact, PredictionChoice::Euler}) {
      config.settings<EkfSettings>().filter.prediction = prediction;
      const TrialSetup setup =
          make_trial_setup(config, scenario, PlantKind::Nlpv, vertices_only(config));
      ASSERT_EQ(setup.A1, nominal_vertices(config)[0]);
      ASSERT_EQ(setup.nominal_model().phi_gain, 0.0);
      ASSERT_EQ(setup.nominal_model().A(setup.scenario.rho(3.7)), setup.A1);
      if (prediction == PredictionChoice::Rk4) {
        // The plant is that model: without noise its step is Φx + ΓBu to rounding.
        TrialSetup probe = setup;
        probe.scenario.process_noise = 0;
        sim::State previous = sim::State::Zero();
        double previous_t = -1, largest = 0;
        run_trial(probe, 3, 0, workspace, [&](const Sample& s) {
          if (previous_t >= 0)
            largest =
                std::max(largest, (s.x - Phi * previous -
                                   Gamma * (setup.scenario.B * setup.scenario.input(previous_t)))
                                      .cwiseAbs()
                                      .maxCoeff());
          previous = s.x;
          previous_t = s.t;
        });
        EXPECT_LE(largest, 1e-13) << name;
      }
      ASSERT_EQ(setup.plan<EkfPlan>().options.prediction,
                resolve_prediction(prediction, ScenarioNoise{}));
      const LinearGaussianRun run =
          run_linear_gaussian(setup, config.campaign.seed, trials, workspace);
      EXPECT_EQ(run.diverged, 0) << name;
      const std::string label = std::string(name) + " " + kPredictionNames.name(prediction);
      std::printf("%s: the EKF beats x = y on every state in %.1f %% of %d trials\n", label.c_str(),
                  100 * run.beats_direct_everywhere, trials);
      for (int j = 0; j < sim::kStates; ++j) {
        const statistics::Summary s = statistics::summarize(run.ekf_mse[j]);
        std::printf(
            "  state %d: mean RMSE^2 = %.9e +- %.1e, P_inf = %.4e, ratio %.3f, sigma_v^2 = %.1e\n",
            j, s.mean, s.ci95, P_inf(j, j), s.mean / P_inf(j, j), sigma_v * sigma_v);
        if (prediction == PredictionChoice::Rk4) {
          EXPECT_NEAR(s.mean, P_inf(j, j), s.ci95) << label << ", state " << j;
          rk4_mse[j] = s.mean;
        }
        if (prediction == PredictionChoice::Euler) {
          EXPECT_GT(s.mean, 1.5 * rk4_mse[j]) << label << ", state " << j;
        }
      }
      if (prediction != PredictionChoice::Euler) {
        EXPECT_GE(run.beats_direct_everywhere, 0.95) << label;
      }
    }
  }
}

TEST(Calibration, AnOptimumBeyondTheInitialGridIsFoundByExtendingIt) {
  // The tuned EKF's q_d grid is set to [1e-14, 1e-12] (ratio 10), far below any useful Q: the
  // optimum lies beyond its top edge. Calibration must extend the grid upward, by the grid's
  // ratio, until the optimum is interior — and find what an exhaustive grid on the same
  // lattice that contains it finds (the independent value), with the same criterion.
  Config config = default_config();
  config.settings<EkfSettings>().filter.noise = NoiseModel::Tuned;
  config.settings<EkfSettings>().filter.q_shape = QShape::Scalar;
  config.campaign.estimators = {EstimatorId::Ekf};
  config.calibration.trials = 4;
  config.calibration.q_min = 1e-14;
  config.calibration.q_max = 1e-12;
  config.calibration.q_points = 3;
  const DesignedObserver vertices = vertices_only(config);
  const Scenario scenario = paper_scenario(1);
  TrialSetup narrow = make_trial_setup(config, scenario, PlantKind::Nlpv, vertices);
  const nlohmann::json ekf = Calibrator(config).calibrate(narrow, 0.5).record.at("ekf");
  const double chosen = ekf.at("chosen").at("q_d").get<double>();
  std::printf("narrow grid [1e-14, 1e-12]: chosen q_d = %.3e after %d candidates beyond the grid\n",
              chosen, ekf.at("extended_candidates").get<int>());
  EXPECT_GT(chosen, 1e-12 * 10);
  EXPECT_GT(ekf.at("extended_candidates").get<int>(), 1);
  EXPECT_FALSE(ekf.at("at_grid_edge").get<bool>());
  EXPECT_TRUE(ekf.at("grid_edges").empty());
  // Interior: the tried values on both sides of the choice score worse.
  bool below = false, above = false;
  for (const nlohmann::json& c : ekf.at("candidates")) {
    const double q = c.at("q_d").get<double>();
    if (c.at("diverged").get<bool>() || q == chosen) continue;
    EXPECT_GT(c.at("criterion").get<double>(), ekf.at("chosen").at("criterion").get<double>());
    below |= q < chosen;
    above |= q > chosen;
  }
  EXPECT_TRUE(below && above);

  // The exhaustive grid 1e-14 … 1e0 (15 values, the same ratio 10) contains the lattice the
  // extension walked; its optimum is interior, so it needs no extension.
  Config wide = config;
  wide.calibration.q_max = 1e0;
  wide.calibration.q_points = 15;
  TrialSetup wide_setup = make_trial_setup(wide, scenario, PlantKind::Nlpv, vertices);
  const nlohmann::json exhaustive = Calibrator(wide).calibrate(wide_setup, 0.5).record.at("ekf");
  EXPECT_EQ(exhaustive.at("extended_candidates").get<int>(), 0);
  const double wide_chosen = exhaustive.at("chosen").at("q_d").get<double>();
  EXPECT_NEAR(wide_chosen, chosen, 1e-12 * chosen);
  EXPECT_NEAR(exhaustive.at("chosen").at("criterion").get<double>(),
              ekf.at("chosen").at("criterion").get<double>(),
              1e-9 * ekf.at("chosen").at("criterion").get<double>());
  EXPECT_NEAR(narrow.plan<EkfPlan>().options.noise.q_d, chosen, 0.0);
}

TEST(Calibration, ADiagonalQIsALatticeMinimumOfTheNormalizedCriterion) {
  // The tuned EKF with a diagonal Q_d on the angles-only case, by the normalized criterion.
  // Independently of the search: the weights are 1/σ_v² for the measured angles and
  // 1/rate_scale² for the rates; the chosen criterion is that weighted sum recomputed from
  // ordinary trials of the calibrated setup; and no single q_j one lattice step up or down
  // (×/÷ the grid ratio) scores lower by more than a tie (0.1 %) — each of those eight neighbours
  // was tried.
  Config config = default_config();
  config.settings<EkfSettings>().filter.noise = NoiseModel::Tuned;
  ASSERT_EQ(config.settings<EkfSettings>().filter.q_shape, QShape::Diagonal);  // the default
  ASSERT_EQ(config.calibration.criterion, CalibrationCriterion::Normalized);   // the default
  config.campaign.estimators = {EstimatorId::Ekf};
  config.calibration.trials = 4;
  const Scenario scenario = paper_scenario(1);
  TrialSetup setup = make_trial_setup(config, scenario, PlantKind::Nlpv, vertices_only(config),
                                      Measurement::Angles);
  const nlohmann::json record = Calibrator(config).calibrate(setup, 0.5).record;
  const nlohmann::json& ekf = record.at("ekf");
  const double sv2 = scenario.measurement_noise * scenario.measurement_noise;
  const double rate2 = config.metrics.rate_scale * config.metrics.rate_scale;
  const std::vector<double> weights{1 / sv2, 1 / rate2, 1 / sv2, 1 / rate2};
  ASSERT_EQ(record.at("weights").size(), 4u);
  for (std::size_t j = 0; j < 4; ++j)
    EXPECT_NEAR(record.at("weights")[j].get<double>(), weights[j], 1e-12 * weights[j]);

  const nlohmann::json& chosen = ekf.at("chosen");
  const double criterion = chosen.at("criterion").get<double>();
  std::array<double, 4> q{};
  for (std::size_t j = 0; j < 4; ++j) q[j] = chosen.at(kDiagonalQKeys[j]).get<double>();
  // The setup runs the chosen diagonal.
  const sim::StateMatrix Q = setup.plan<EkfPlan>().options.noise.Q_d();
  for (int j = 0; j < 4; ++j) EXPECT_EQ(Q(j, j), q[static_cast<std::size_t>(j)]);
  EXPECT_EQ((Q - sim::StateMatrix(Q.diagonal().asDiagonal())).norm(), 0.0);

  // The criterion recomputed from ordinary trials on the calibration indices.
  TrialSetup check = setup;
  check.metrics.steady_from = config.calibration.from;
  TrialWorkspace workspace{sim::Arm(config.arm)};
  double sum = 0;
  for (std::int64_t i = 0; i < config.calibration.trials; ++i) {
    const TrialResult result =
        run_trial(check, config.campaign.seed,
                  kCalibrationFirstIndex + static_cast<std::uint64_t>(i), workspace);
    const auto& rmse = result.outcome(EstimatorId::Ekf)->metrics[MetricId::SteadyRmse];
    for (std::size_t j = 0; j < 4; ++j) sum += weights[j] * rmse[j] * rmse[j];
  }
  EXPECT_NEAR(sum / static_cast<double>(config.calibration.trials), criterion, 1e-12 * criterion);

  // Every one-step neighbour was tried and none is better.
  const double ratio = std::sqrt(10.0);  // the default grid: 17 values over 8 decades
  const auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b); };
  double best_scalar = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < 4; ++j)
    for (const double factor : {ratio, 1 / ratio}) {
      bool tried = false;
      for (const nlohmann::json& c : ekf.at("candidates")) {
        bool match = true;
        for (std::size_t k = 0; k < 4; ++k)
          match &= same(c.at(kDiagonalQKeys[k]).get<double>(), k == j ? q[k] * factor : q[k]);
        if (!match) continue;
        tried = true;
        if (!c.at("diverged").get<bool>()) {
          // Within 1e-3 of each other two criteria tie (model/calibration.cpp kTieTolerance).
          EXPECT_GE(c.at("criterion").get<double>(), criterion * (1 - 1e-3))
              << "q_x" << j + 1 << " × " << factor;
        }
      }
      EXPECT_TRUE(tried) << "q_x" << j + 1 << " × " << factor << " was not tried";
    }
  for (const nlohmann::json& c : ekf.at("candidates")) {
    const double q1 = c.at("q_x1").get<double>();
    bool equal = !c.at("diverged").get<bool>();
    for (const char* key : kDiagonalQKeys) equal &= c.at(key).get<double>() == q1;
    if (equal) best_scalar = std::min(best_scalar, c.at("criterion").get<double>());
  }
  EXPECT_LE(criterion, best_scalar);
  EXPECT_FALSE(ekf.at("at_grid_edge").get<bool>());
  std::printf(
      "diagonal q = (%.2e, %.2e, %.2e, %.2e): criterion %.4g against %.4g for the best "
      "scalar; %d candidates beyond the grid, %d rounds\n",
      q[0], q[1], q[2], q[3], criterion, best_scalar, ekf.at("extended_candidates").get<int>(),
      record.at("search_rounds").get<int>());
}

TEST(Calibration, TheAccelerationShapeIsTheCovarianceOfAHeldAcceleration) {
  // q_shape = "acceleration": Q_d = q_d S with S per joint the covariance of (Δθ, Δθ̇) =
  // (Δt²a/2, Δt a) over Δt² — written out here from the kinematics.
  Config config = default_config();
  config.settings<EkfSettings>().filter.noise = NoiseModel::Tuned;
  config.settings<EkfSettings>().filter.q_shape = QShape::Acceleration;
  config.campaign.estimators = {EstimatorId::Ekf};
  config.calibration.trials = 2;
  config.calibration.q_points = 5;
  const Scenario scenario = paper_scenario(1);
  TrialSetup setup = make_trial_setup(config, scenario, PlantKind::Nlpv, vertices_only(config));
  const nlohmann::json ekf = Calibrator(config).calibrate(setup, 0.5).record.at("ekf");
  const double q_d = ekf.at("chosen").at("q_d").get<double>();
  const double h = scenario.dt;
  const Eigen::Vector2d g(h * h / 2, h);  // (Δθ, Δθ̇) per unit acceleration
  sim::StateMatrix expected = sim::StateMatrix::Zero();
  expected.block<2, 2>(0, 0) = expected.block<2, 2>(2, 2) = g * g.transpose() / (h * h);
  const sim::StateMatrix Q = setup.plan<EkfPlan>().options.noise.Q_d();
  EXPECT_LT((Q - q_d * expected).norm(), 1e-15 * q_d);
}

TEST(Calibration, TheObserversGridExtendsToAHardLimitOrAnInteriorOptimum) {
  // The calibrated H∞ observer with a two-value α grid [0, 1] and r, w fixed: wherever its
  // optimum lies, calibration ends interior on α or at α's hard limit (0 or 1000), and the
  // chosen criterion is no worse than any initial grid point's.
  Config config = default_config();
  config.settings<HinfSettings>().tuning_mode = HinfTuning::Calibrated;
  config.settings<HinfSettings>().disk_radii = {0.9};
  config.settings<HinfSettings>().alphas = {0.0, 1.0};
  config.settings<HinfSettings>().noise_weights = {1.0};
  config.campaign.estimators = {EstimatorId::Hinf};
  config.calibration.trials = 4;
  config.synthesis.measurement = Measurement::Angles;
  Scenario scenario = paper_scenario(1);
  scenario.measurement = Measurement::Angles;
  TrialSetup setup = make_trial_setup(config, scenario, PlantKind::Nlpv, vertices_only(config));
  const nlohmann::json hinf = Calibrator(config).calibrate(setup, 0.5).record.at("hinf");
  const double alpha = hinf.at("chosen").at("alpha").get<double>();
  const double criterion = hinf.at("chosen").at("criterion").get<double>();
  std::printf("alpha grid [0, 1]: chosen alpha = %g, %d candidates beyond the grid, edges %s\n",
              alpha, hinf.at("extended_candidates").get<int>(),
              hinf.at("grid_edges").dump().c_str());
  for (const nlohmann::json& edge : hinf.at("grid_edges")) {
    EXPECT_EQ(edge.at("axis"), "alpha");
    EXPECT_EQ(edge.at("why"), "hard limit");
    EXPECT_TRUE(alpha == 0.0 || alpha == 1000.0) << alpha;
  }
  EXPECT_EQ(hinf.at("at_grid_edge").get<bool>(), !hinf.at("grid_edges").empty());
  for (const nlohmann::json& c : hinf.at("candidates"))
    if (c.contains("criterion") && c.at("criterion").is_number()) {
      const double a = c.at("alpha").get<double>();
      if (a == 0.0 || a == 1.0) {
        EXPECT_LE(criterion, c.at("criterion").get<double>());
      }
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

  // One scalar q_d by the unweighted sum (the diagonal shape and the normalized criterion
  // have their own test in tests/study/meaningful_study_test.cpp).
  Config config = default_config();
  config.settings<EkfSettings>().filter.noise = NoiseModel::Tuned;
  config.settings<EkfSettings>().filter.q_shape = QShape::Scalar;
  config.calibration.criterion = CalibrationCriterion::Sum;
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

  // The choice is a grid value (or one beyond its edge), and its criterion the smallest of
  // the non-diverged ones.
  const std::vector<double> grid = config.calibration.q_grid();
  EXPECT_EQ(ekf.at("grid_candidates").get<std::size_t>(), grid.size());
  ASSERT_EQ(ekf.at("candidates").size(),
            grid.size() + ekf.at("extended_candidates").get<std::size_t>());
  EXPECT_FALSE(ekf.at("at_grid_edge").get<bool>());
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
