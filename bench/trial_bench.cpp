// Per-step and per-trial costs (issue 4 targets: nlpv trial <= 1 ms per core; multibody
// trial <= 1.25x the bare Simbody integration of the same trajectory).
#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "hinfmc/config/config.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
#include "hinfmc/estimators/ukf.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/trial.hpp"
#include "hinfmc/sim/batch.hpp"
#include "hinfmc/sim/estimators.hpp"
#include "hinfmc/sim/plants.hpp"

namespace {

using namespace hinfmc;

/// Designed once per process: the default (bounded-real, disk, C = I) observer.
const study::DesignedObserver& observer() {
  static const study::DesignedObserver designed =
      study::design_observer(study::default_config(), study::Measurement::Full, 0.5);
  return designed;
}

study::TrialSetup setup_for(study::PlantKind plant) {
  return study::make_trial_setup(study::default_config(), study::paper_scenario(1), plant,
                                 observer());
}

void BM_NlpvPlantStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  sim::NlpvPlant plant(
      setup.nominal_model(), sim::ModelUncertainty{},
      [](double t) { return 0.5 + 0.5 * std::sin(t); }, 0.01);
  plant.reset(sim::State::Zero(), 0);
  const sim::Input u = sim::Input::Constant(4, 0.3);
  const sim::State omega = sim::State::Constant(1e-3);
  for (auto _ : state) benchmark::DoNotOptimize(plant.step(u, omega));
}
BENCHMARK(BM_NlpvPlantStep);

/// One estimator step on the paper-1 nominal model with C = I (arg 0) or angles only (arg 1).
template <typename Build>
void estimator_step(benchmark::State& state, const Build& build) {
  const study::Measurement measurement =
      state.range(0) == 0 ? study::Measurement::Full : study::Measurement::Angles;
  const sim::OutputMatrix C = study::output_matrix(measurement);
  std::unique_ptr<sim::Estimator> estimator = build(C);
  const sim::Output y = sim::Output::Constant(C.rows(), 0.1);
  estimator->reset(sim::State::Ones(), y);
  const sim::Input u = sim::Input::Constant(4, 0.3);
  for (auto _ : state) {
    estimator->step(0.4, u, y);
    benchmark::DoNotOptimize(estimator->estimate());
  }
  state.SetLabel(study::to_string(measurement));
}

void BM_HinfObserverStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  estimator_step(state, [&](const sim::OutputMatrix& C) {
    // The C = I gains; on angles only the step costs the same with the first two columns.
    const Eigen::Index p = C.rows();
    return std::make_unique<sim::HinfObserver>(setup.nominal_model(), C, setup.L1.leftCols(p),
                                               setup.L2.leftCols(p), 0.01);
  });
}
BENCHMARK(BM_HinfObserverStep)->Arg(0)->Arg(1);

void BM_PaperEkfStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  estimator_step(state, [&](const sim::OutputMatrix& C) {
    return std::make_unique<sim::PaperExtendedKalmanFilter>(setup.nominal_model(), C, 0.01);
  });
}
BENCHMARK(BM_PaperEkfStep)->Arg(0)->Arg(1);

void BM_DiscreteEkfStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  estimator_step(state, [&](const sim::OutputMatrix& C) {
    return std::make_unique<sim::DiscreteExtendedKalmanFilter>(setup.nominal_model(), C, 0.01);
  });
}
BENCHMARK(BM_DiscreteEkfStep)->Arg(0)->Arg(1);

void BM_UkfStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  estimator_step(state, [&](const sim::OutputMatrix& C) {
    return std::make_unique<sim::UnscentedKalmanFilter>(setup.nominal_model(), C, 0.01);
  });
}
BENCHMARK(BM_UkfStep)->Arg(0)->Arg(1);

void BM_DirectStep(benchmark::State& state) {
  estimator_step(state, [&](const sim::OutputMatrix& C) {
    return std::make_unique<sim::DirectEstimator>(C, 0.01);
  });
}
BENCHMARK(BM_DirectStep)->Arg(0)->Arg(1);

/// One step of a batch kernel (sim/batch.hpp): kLaneWidth trials at once; `per_trial` is
/// the time per trial-step (the rows above are the single-trial reference classes).
template <typename Build>
void batch_step(benchmark::State& state, const Build& build) {
  const study::Measurement measurement =
      state.range(0) == 0 ? study::Measurement::Full : study::Measurement::Angles;
  const sim::OutputMatrix C = study::output_matrix(measurement);
  std::unique_ptr<sim::BatchEstimator> estimator = build(C);
  sim::BatchOutput y{};
  sim::BatchState x{};
  for (int l = 0; l < sim::kLaneWidth; ++l) {
    sim::set_lane(x, l, sim::State::Ones());
    for (Eigen::Index i = 0; i < C.rows(); ++i) y[static_cast<std::size_t>(i)][l] = 0.1;
  }
  estimator->reset(x, y);
  const sim::Input u = sim::Input::Constant(4, 0.3);
  const sim::Lanes rho = sim::Lanes::all(0.4);
  for (auto _ : state) {
    estimator->step(rho, u, y);
    benchmark::DoNotOptimize(estimator->estimate());
  }
  state.counters["per_trial"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * sim::kLaneWidth,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(study::to_string(measurement) + ", " + sim::lane_instruction_set());
}

void BM_BatchHinfStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  batch_step(state, [&](const sim::OutputMatrix& C) {
    const Eigen::Index p = C.rows();
    return sim::make_batch_hinf(setup.nominal_model(), C, setup.L1.leftCols(p),
                                setup.L2.leftCols(p), 0.01,
                                static_cast<sim::Prediction>(state.range(1)));
  });
}
BENCHMARK(BM_BatchHinfStep)->ArgsProduct({{0, 1}, {0, 1, 2}});

void BM_BatchPaperEkfStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  batch_step(state, [&](const sim::OutputMatrix& C) {
    return sim::make_batch_paper_ekf(setup.nominal_model(), C, 0.01, sim::PaperEkfOptions{});
  });
}
BENCHMARK(BM_BatchPaperEkfStep)->Arg(0)->Arg(1);

/// The filters' options for the benchmark's second argument: 0 the Euler prediction, 1 rk4,
/// 2 exact, each with its matched noise (held through Γ_k for rk4 and exact).
sim::DiscreteFilterOptions filter_options(std::int64_t prediction) {
  sim::DiscreteFilterOptions options;
  options.prediction = static_cast<sim::Prediction>(prediction);
  if (options.prediction != sim::Prediction::Euler) {
    options.noise.q_d = 0;
    options.noise.held_variance = 2.5e-5;
  }
  return options;
}

void BM_BatchDiscreteEkfStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  batch_step(state, [&](const sim::OutputMatrix& C) {
    return sim::make_batch_discrete_ekf(setup.nominal_model(), C, 0.01,
                                        filter_options(state.range(1)));
  });
}
BENCHMARK(BM_BatchDiscreteEkfStep)->ArgsProduct({{0, 1}, {0, 1, 2}});

void BM_BatchUkfStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  batch_step(state, [&](const sim::OutputMatrix& C) {
    sim::UnscentedOptions options;
    options.filter = filter_options(state.range(1));
    return sim::make_batch_ukf(setup.nominal_model(), C, 0.01, options);
  });
}
BENCHMARK(BM_BatchUkfStep)->ArgsProduct({{0, 1}, {0, 1, 2}});

// The robust competitors run one reference filter per lane (sim/lane_by_lane.cpp): compare
// with BM_BatchDiscreteEkfStep at the same C and prediction (range 1).
void BM_BatchAdaptiveEkfStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  batch_step(state, [&](const sim::OutputMatrix& C) {
    sim::AdaptiveFilterOptions options;
    options.filter = filter_options(state.range(1));
    options.window = 64;
    return sim::make_batch_adaptive_ekf(setup.nominal_model(), C, 0.01, options);
  });
}
BENCHMARK(BM_BatchAdaptiveEkfStep)->ArgsProduct({{0, 1}, {0, 1}});

/// An IMM over three payload hypotheses (the default study's 0, 0.5, 1 kg).
void BM_BatchImmStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  const study::EstimatorCase c = setup.estimator_case();
  batch_step(state, [&](const sim::OutputMatrix& C) {
    sim::ImmOptions options;
    options.filter = filter_options(state.range(1));
    for (double payload : {0.0, 0.5, 1.0}) options.models.push_back(c.model_at_payload(payload));
    options.transition = Eigen::MatrixXd::Constant(3, 3, 0.0005);
    options.transition.diagonal().setConstant(0.999);
    options.initial = Eigen::VectorXd::Constant(3, 1.0 / 3);
    return sim::make_batch_imm(C, 0.01, options);
  });
}
BENCHMARK(BM_BatchImmStep)->ArgsProduct({{0, 1}, {0, 1}});

void BM_BatchDirectStep(benchmark::State& state) {
  batch_step(state, [&](const sim::OutputMatrix& C) { return sim::make_batch_direct(C, 0.01); });
}
BENCHMARK(BM_BatchDirectStep)->Arg(0)->Arg(1);

void BM_BatchNlpvPlantStep(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  std::array<sim::NlpvModel, sim::kLaneWidth> truths;
  truths.fill(setup.nominal_model());
  sim::BatchNlpvPlant plant(
      truths, {}, [](double t) { return 0.5 + 0.5 * std::sin(t); }, 0.01);
  plant.reset(sim::BatchState{}, 0);
  const sim::Input u = sim::Input::Constant(4, 0.3);
  sim::BatchState omega;
  for (int l = 0; l < sim::kLaneWidth; ++l) sim::set_lane(omega, l, sim::State::Constant(1e-3));
  for (auto _ : state) benchmark::DoNotOptimize(plant.step(u, omega));
  state.counters["per_trial"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * sim::kLaneWidth,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(sim::lane_instruction_set());
}
BENCHMARK(BM_BatchNlpvPlantStep);

/// One whole trial (1000 steps, plant + every estimator — hinf, ekf, ukf, direct — + noise +
/// metrics); a new payload per trial, as in a campaign. Arg 0 nlpv, 1 multibody (the default
/// rk4), 2 multibody with the setting before issue 15 (RK-Merson at 10⁻⁶).
void BM_Trial(benchmark::State& state) {
  const bool before = state.range(0) == 2;
  const auto plant =
      before ? study::PlantKind::Multibody : static_cast<study::PlantKind>(state.range(0));
  study::TrialSetup setup = setup_for(plant);
  if (before) setup.multibody = sim::SimulationOptions{sim::Integrator::RungeKuttaMerson, 1e-6, 1};
  study::TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
  std::uint64_t index = 0;
  for (auto _ : state) benchmark::DoNotOptimize(study::run_trial(setup, 1, index++, workspace));
  state.SetLabel(study::to_string(plant) + " " + sim::to_string(setup.multibody.integrator));
}
BENCHMARK(BM_Trial)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Trial)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Trial)->Arg(2)->Unit(benchmark::kMillisecond);

/// One calibration round's trial: a multibody trial with 8 EKF candidates (run_trials_with),
/// Arg 0 stepping the plant, Arg 1 replaying its recorded states (what calibration does
/// after its first round: the same numbers, the cost of the estimators alone).
void BM_CalibrationTrial(benchmark::State& state) {
  const bool replay = state.range(0) == 1;
  const study::TrialSetup setup = setup_for(study::PlantKind::Multibody);
  const study::EstimatorCase estimator_case = setup.estimator_case();
  std::vector<std::unique_ptr<sim::BatchEstimator>> candidates;
  for (int i = 0; i < 8; ++i)
    candidates.push_back(setup.plans.at(vocabulary::EstimatorId::Ekf).make_batch(estimator_case));
  study::TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
  study::PlantRecording recording;
  if (replay) study::run_trials_with(setup, 1, {0}, workspace, candidates, &recording);
  for (auto _ : state)
    benchmark::DoNotOptimize(study::run_trials_with(setup, 1, {0}, workspace, candidates,
                                                    replay ? &recording : nullptr));
  state.SetLabel(replay ? "replayed plant" : "plant stepped");
}
BENCHMARK(BM_CalibrationTrial)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// nlpv trials in batches of kLaneWidth, as a campaign runs them (run_trial_batch);
/// `per_trial` is the time per trial-scenario. Arg 0: every estimator (as BM_Trial/0, which
/// runs one trial alone: a batch with one trial in its lanes); arg 1: the issue-15 pair, the
/// H∞ observer and the paper's EKF (the estimators of bench/campaigns/nlpv-1000.toml).
void BM_NlpvTrialBatch(benchmark::State& state) {
  study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  if (state.range(0) == 1) {
    setup.estimators = {vocabulary::EstimatorId::Hinf, vocabulary::EstimatorId::Ekf};
    setup.plan<study::EkfPlan>().variant = study::EkfVariant::Paper;
  }
  study::TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
  std::uint64_t index = 0;
  for (auto _ : state) {
    std::vector<std::uint64_t> batch;
    for (int l = 0; l < sim::kLaneWidth; ++l) batch.push_back(index++);
    benchmark::DoNotOptimize(study::run_trial_batch(setup, 1, batch, workspace));
  }
  state.counters["per_trial"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * sim::kLaneWidth,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(state.range(0) == 1 ? "hinf + paper EKF" : "every estimator") + ", " +
                 sim::lane_instruction_set());
}
BENCHMARK(BM_NlpvTrialBatch)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NlpvTrialBatch)->Arg(1)->Unit(benchmark::kMillisecond);

/// One nlpv trial-scenario with the issue-15 pair, run alone (run_trial: the trial in
/// every lane of one batch), as the worst-case search and `hinfmc trial` run it.
void BM_NlpvTrialHinfPaperEkf(benchmark::State& state) {
  study::TrialSetup setup = setup_for(study::PlantKind::Nlpv);
  setup.estimators = {vocabulary::EstimatorId::Hinf, vocabulary::EstimatorId::Ekf};
  setup.plan<study::EkfPlan>().variant = study::EkfVariant::Paper;
  study::TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
  std::uint64_t index = 0;
  for (auto _ : state) benchmark::DoNotOptimize(study::run_trial(setup, 1, index++, workspace));
}
BENCHMARK(BM_NlpvTrialHinfPaperEkf)->Unit(benchmark::kMillisecond);

/// The bare Simbody integration of the trajectory a multibody trial simulates: same
/// integrator, accuracy, payload and the same joint torques (recorded from a trial's plant).
void BM_BareSimbodyOfTrialTrajectory(benchmark::State& state) {
  const study::TrialSetup setup = setup_for(study::PlantKind::Multibody);
  sim::Arm arm(setup.nominal_arm);
  sim::MultibodyPlant plant(arm, setup.scenario.B, sim::ModelUncertainty{}, 0.01, setup.multibody);
  plant.reset(setup.scenario.x0, 0);
  std::vector<sim::Vector2d> torques;
  for (int k = 0; k < setup.scenario.steps(); ++k) {
    plant.step(setup.scenario.input(0.01 * k), sim::State::Zero());
    torques.push_back(plant.last_torque());
  }
  sim::Arm bare(setup.nominal_arm);
  for (auto _ : state) {
    bare.start(setup.scenario.x0, setup.multibody);
    for (const sim::Vector2d& tau : torques) benchmark::DoNotOptimize(bare.advance(tau, 0.01));
  }
}
BENCHMARK(BM_BareSimbodyOfTrialTrajectory)->Unit(benchmark::kMillisecond);

}  // namespace
