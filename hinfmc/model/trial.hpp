#pragma once
// One seeded trial: sample the trial's uncertainty, simulate a plant, run the setup's
// estimators (vocabulary/estimator_table.hpp) on its noisy measurements, and measure each
// (DESIGN.md §4–§8).
//
// Algorithm of run_trial(setup, seed, index):
//   draw payload, link perturbations and ΔA from their streams (seed, index, stream)
//   build the true plant: nlpv → vertices linearized on the perturbed Simbody arm;
//                         multibody → the perturbed Simbody arm itself
//   x₀, x̂₀ from the scenario;  y₀ = C x₀ + v₀
//   for k = 0 .. N−1, t = kΔt:
//     u_k = u(t), ρ_k = ρ(t) (or from the measured angles), ω_k = σ_ω ξ (ξ of the
//     [noise] process class; N(0, I) by default), v_k likewise
//     x_{k+1} = plant.step(u_k, ω_k);  y_{k+1} = C x_{k+1} + v_{k+1}
//     every estimator of the setup: x̂_{k+1} from x̂_k, ρ_k, u_k and y_{k+1} (the one
//     information pattern of sim/estimators.hpp: x̂_k uses y_0..y_k)
//     an estimate that turns non-finite or leaves |x̂| <= divergence_threshold is marked
//     diverged at t_{k+1} and no longer measured (its metrics become NaN; in a batch its
//     lane is still stepped, its numbers confined to that lane)
//   metrics over every sample k = 0..N (steady-state ones over t_k >= T_s), accumulated on
//   the fly (model/metric_accumulator.hpp)
//
// The plant and the estimators are the batch kernels of sim/batch.hpp: run_trial_batch()
// runs up to sim::kLaneWidth nlpv trials in lock step, one per SIMD lane, and run_trial()
// is a batch whose lane 0 is the trial. A trial's numbers are the same bits in either, in
// any lane (tests/model/trial_batch_test.cpp). A multibody trial runs alone: the Simbody
// arm is one plant, and its state is every lane's.
//
// Thread safety: `setup` is read-only and may be shared by all threads; a TrialWorkspace
// (which owns a Simbody Arm) belongs to one thread. Results depend only on
// (setup, seed, index), never on the thread or on the order trials run in.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinfmc/config/plant_settings.hpp"
#include "hinfmc/config/scenario.hpp"
#include "hinfmc/estimators/registry.hpp"
#include "hinfmc/model/metric_accumulator.hpp"
#include "hinfmc/sim/arm.hpp"
#include "hinfmc/sim/batch.hpp"
#include "hinfmc/sim/estimators.hpp"
#include "hinfmc/sim/plants.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"

namespace hinfmc::study {

/// Thrown by a trial whose true state leaves |x_j| <= divergence_threshold: the plant's
/// failure (a campaign records the trial as failed with what(); calibration skips it).
struct PlantLeftEnvelope : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TrialSetup {
  Scenario scenario;
  PlantKind plant = PlantKind::Nlpv;
  sim::ArmParameters nominal_arm;
  std::array<sim::Vector2d, 2> operating_points;
  /// Nominal vertices (estimators' model and, for nlpv without payload change, the plant).
  sim::StateMatrix A1 = sim::StateMatrix::Zero(), A2 = sim::StateMatrix::Zero();
  /// True when A1, A2 are the arm's linearizations (then an nlpv trial's true vertices
  /// follow its sampled arm); false for user-given vertices, which payload changes cannot
  /// move (only ΔA perturbs them).
  bool vertices_from_arm = true;
  /// The estimators the trial runs, in the campaign's order (each at most once).
  std::vector<vocabulary::EstimatorId> estimators = vocabulary::default_estimators();
  /// Certified observer gains for the scenario's C (4 × p each).
  sim::GainMatrix L1, L2;
  double gamma = 0;
  /// The design's noise weight w: γ bounds ‖e‖₂ / ‖(w̃, v/w)‖₂, so the empirical L2 gain
  /// weighs v by 1/w.
  double noise_weight = 1.0;
  /// Every estimator's plan (estimators/): its settings resolved for this scenario, and
  /// the tuned values of its calibration, when one ran. plan<EkfPlan>() is the EKF's.
  EstimatorPlanSet plans;
  sim::PlantIntegrator nlpv_integrator = sim::PlantIntegrator::RungeKutta4;
  sim::SimulationOptions multibody;
  UncertaintyModel uncertainty;
  /// The payload range of the tuning conditions (kg): an IMM's default hypotheses span it.
  double tuning_payload_lo = 0, tuning_payload_hi = 0;
  NoiseSettings noise;                ///< the classes ω and v are drawn from
  double divergence_threshold = 1e3;  ///< |x̂_j| beyond this is divergence
  MetricSettings metrics;             ///< the steady-state window and the convergence band
  /// The ‖ΔA‖₂ bound of the design (its problem's L_φ): a trial is covered when its
  /// uncertainty_norm is at most this (on the nlpv plant).
  double certified_L_phi = 0.09;

  sim::NlpvModel nominal_model() const;
  /// What the plans are built into: the nominal model, the scenario's C and Δt, the gains.
  EstimatorCase estimator_case() const;
  template <typename P>
  P& plan() {
    return plans.get<P>();
  }
  template <typename P>
  const P& plan() const {
    return plans.get<P>();
  }
};

struct EstimatorOutcome {
  vocabulary::EstimatorId estimator = vocabulary::EstimatorId::Hinf;
  StateMetrics metrics;
  bool diverged = false;
  double diverged_at = 0;  ///< s; meaningful when diverged
};

struct TrialResult {
  std::uint64_t seed = 0;
  std::uint64_t index = 0;
  double payload = 0;       ///< kg, sampled
  double delta_a_norm = 0;  ///< ‖ΔA₀‖₂, sampled
  /// max_i ‖A_i(trial) − A_i(nominal)‖₂ + ‖ΔA₀‖₂: the model error the certificate's L_φ
  /// must bound (A_i(trial): the trial's arm linearized at the operating points).
  double uncertainty_norm = 0;
  /// The trial lies inside the set the design certified: an nlpv plant (the model's
  /// structure) with uncertainty_norm <= the design's L_φ. A multibody trial never is (no
  /// Φ = a·sin x; nonlinear arm dynamics between and beyond the vertices).
  bool covered = false;
  /// One outcome per estimator of the setup, in the setup's order.
  std::vector<EstimatorOutcome> outcomes;
  /// The outcome of `estimator`, or nullptr when the setup did not run it.
  const EstimatorOutcome* outcome(vocabulary::EstimatorId estimator) const;
  /// √(Σ‖e‖² / Σ(‖w̃‖² + ‖v/w‖²)) of the H∞ observer when it runs and x̂₀ = x₀ (w the
  /// design's noise weight), NaN otherwise.
  double l2_gain = 0;
  std::int64_t samples = 0;  ///< samples k = 0..N simulated
};

/// One sample of a trial, for series output (not kept by the trial).
struct Sample {
  double t;
  double rho;
  const sim::State& x;
  /// Each estimator's estimate, indexed by vocabulary::index_of(EstimatorId); nullptr for
  /// an estimator the setup does not run; NaN after divergence.
  std::array<const sim::State*, vocabulary::kEstimatorCount> estimates;
  const sim::Output& y;
};
using SampleSink = std::function<void(const Sample&)>;

/// Per-thread resources of the trial loop (a Simbody arm, rebuilt per trial as needed).
struct TrialWorkspace {
  sim::Arm arm;
};

/// Chosen values in place of a trial's sampled ones (the worst-case search): every other draw
/// — link perturbations, the ΔA phase, the noise — still comes from the trial's streams,
/// which are consumed exactly as without the override.
struct TrialOverride {
  std::optional<double> payload;            ///< kg
  std::optional<sim::StateMatrix> delta_a;  ///< ΔA₀ (its time variation as configured)
  std::optional<sim::State> x_hat0;         ///< the estimators' initial estimate
};

/// The payload and ΔA₀ that trial (seed, index) of `setup` samples, as an override that
/// replays them bit for bit (x̂₀ left to the scenario).
TrialOverride sampled_override(const TrialSetup& setup, std::uint64_t seed, std::uint64_t index);

/// Runs one trial. `sink`, when given, receives every sample k = 0..N in order; `override`,
/// when given, replaces the sampled values it holds.
TrialResult run_trial(const TrialSetup& setup, std::uint64_t seed, std::uint64_t index,
                      TrialWorkspace& workspace, const SampleSink& sink = nullptr,
                      const TrialOverride* override = nullptr);

/// One trial of a batch: its result, or the reason its plant left the envelope (what
/// run_trial() throws as PlantLeftEnvelope).
struct BatchTrial {
  TrialResult result;
  std::string plant_failure;
  bool failed() const { return !plant_failure.empty(); }
};

/// The trials `indices` of `setup` (sampled values, no sink), in batches of
/// sim::kLaneWidth consecutive entries (a multibody setup: one at a time). Entry i equals
/// run_trial(setup, seed, indices[i], …) bit for bit, or its PlantLeftEnvelope reason.
std::vector<BatchTrial> run_trial_batch(const TrialSetup& setup, std::uint64_t seed,
                                        const std::vector<std::uint64_t>& indices,
                                        TrialWorkspace& workspace);

/// The estimator `id` of `setup`, for its scenario's C and Δt, as a batch kernel.
std::unique_ptr<sim::BatchEstimator> make_estimator(const TrialSetup& setup,
                                                    vocabulary::EstimatorId id);

/// The trials `indices` of `setup` — 1..sim::kLaneWidth of them in one batch; a multibody
/// setup takes one — with caller-built estimators in place of the setup's: one plant
/// trajectory per trial for many candidates (calibration). Entry i is indices[i]'s result or
/// plant failure, as in run_trial_batch(); outcome j belongs to `estimators[j]`, its
/// `estimator` field is meaningless, and l2_gain is NaN.
///
/// `recording`, when given, holds the batch's true states: empty, it is filled as the plant
/// steps; filled, the plant is not stepped and the states are replayed. Every random stream
/// is consumed as without it, so a replay gives the same numbers bit for bit while costing
/// only the estimators (calibration runs the same trials for round after round of candidates,
/// and a multibody plant costs far more than a filter). It belongs to one (setup, seed,
/// indices).
struct PlantRecording {
  std::vector<sim::BatchState> states;  ///< x_{k+1} of every lane, k = 0, 1, …
  bool complete = false;                ///< a whole trial loop has been recorded
};

std::vector<BatchTrial> run_trials_with(
    const TrialSetup& setup, std::uint64_t seed, const std::vector<std::uint64_t>& indices,
    TrialWorkspace& workspace, const std::vector<std::unique_ptr<sim::BatchEstimator>>& estimators,
    PlantRecording* recording = nullptr);

}  // namespace hinfmc::study
