#pragma once
// Batches of trials in lock step: the nlpv plant and every estimator advance kLaneWidth
// independent trials at once, one trial per SIMD lane, structure of arrays (issue #15).
//
// What a lane computes depends only on that lane's inputs: every operation is elementwise
// IEEE-754 arithmetic (+ − × ÷ √, exact or correctly rounded), a select in place of a
// branch, or one of SLEEF's deterministic `cinz` elementary functions, whose results do not
// depend on the vector extension that computes them (SSE2, AVX or scalar C give the same
// bits). So a trial gives the same numbers in lane 0 of a lone batch as in any lane of any
// batch, on any thread, and with the SSE2 or the AVX build of this library.
//
// The single-trial classes of sim/estimators.hpp and sim/plants.hpp are the reference
// implementation (Eigen, glibc's libm): tests/sim/batch_test.cpp checks every batch kernel
// against them. Trials run the batch kernels.
//
// ABI: the lane vector type lives only in the .cpp files of the batch kernels (compiled
// with the build's SIMD flags). This header passes lanes as `Lanes`, a plain array, so
// callers compiled without those flags exchange them safely.
//
// Thread safety: a kernel object holds its batch's mutable state; use one per thread.
#include <array>
#include <functional>
#include <memory>

#include "hinfmc/sim/estimators.hpp"
#include "hinfmc/sim/lane_types.hpp"
#include "hinfmc/sim/nlpv_model.hpp"
#include "hinfmc/sim/plants.hpp"

namespace hinfmc::sim {

/// x of `lane` / the batch with x in every lane.
State lane_state(const BatchState& x, int lane);
void set_lane(BatchState& x, int lane, const State& value);

/// The SIMD instruction set the kernels were built for ("avx" or "sse2").
const char* lane_instruction_set();

/// The kernels' elementary functions on each lane — sin, cos, sincos (both parts) and log
/// of x — for tests: they must equal SLEEF's scalar and SSE2 cinz functions bit for bit.
struct LaneElementary {
  Lanes sin, cos, sincos_sin, sincos_cos, log;
};
LaneElementary lane_elementary(const Lanes& x);

/// Box–Muller on each lane, with SLEEF's deterministic log and sincos:
///   r = √(−2 ln u1),  z_cos = r cos 2πu2,  z_sin = r sin 2πu2   (u1 in (0, 1]).
/// box_muller_one() is the same formula on one value, bit for bit (SLEEF's scalar cinz).
void box_muller(const Lanes& u1, const Lanes& u2, Lanes& z_cos, Lanes& z_sin);
void box_muller_one(double u1, double u2, double& z_cos, double& z_sin);

/// The estimators of sim/estimators.hpp on a batch: the same equations, the same
/// information pattern (reset() receives y₀; step() takes x̂_k to x̂_{k+1} with y_{k+1}).
/// ρ may differ per lane (a measured schedule); u is shared (a function of time).
class BatchEstimator {
 public:
  virtual ~BatchEstimator() = default;
  virtual void reset(const BatchState& x_hat0, const BatchOutput& y0) = 0;
  /// ρ over the interval per lane (a single Lanes is held), u held over it, y_{k+1}.
  virtual void step(const LaneSchedule& rho, const Input& u, const BatchOutput& y_next) = 0;
  virtual const BatchState& estimate() const = 0;
};

/// Each as its namesake in sim/estimators.hpp, with its arguments (validated alike).
std::unique_ptr<BatchEstimator> make_batch_hinf(const NlpvModel& model, const OutputMatrix& C,
                                                const GainMatrix& L1, const GainMatrix& L2,
                                                double dt,
                                                Prediction prediction = Prediction::Euler);
std::unique_ptr<BatchEstimator> make_batch_paper_ekf(const NlpvModel& model, const OutputMatrix& C,
                                                     double dt, const PaperEkfOptions& options);
std::unique_ptr<BatchEstimator> make_batch_discrete_ekf(const NlpvModel& model,
                                                        const OutputMatrix& C, double dt,
                                                        const DiscreteFilterOptions& options);
std::unique_ptr<BatchEstimator> make_batch_ukf(const NlpvModel& model, const OutputMatrix& C,
                                               double dt, const UnscentedOptions& options);
std::unique_ptr<BatchEstimator> make_batch_direct(const OutputMatrix& C, double dt);
/// The adaptive EKF, one reference filter per lane (sim/lane_by_lane.cpp): its windowed
/// innovation covariance gains nothing from lock step.
std::unique_ptr<BatchEstimator> make_batch_adaptive_ekf(const NlpvModel& model,
                                                        const OutputMatrix& C, double dt,
                                                        const AdaptiveFilterOptions& options);
/// The IMM filter, one reference filter per lane (its modes' mixing is per-lane work).
std::unique_ptr<BatchEstimator> make_batch_imm(const OutputMatrix& C, double dt,
                                               const ImmOptions& options);

/// The nlpv plant of sim/plants.hpp (NlpvPlant) on a batch. Each lane has its own true
/// vertices A₁, A₂ and ΔA₀ (and phase); B, a, the input model, ΔA's time variation and the
/// schedule ρ(t) are the batch's (the trial setup's). ρ(t) and u are evaluated once per
/// stage time for all lanes.
class BatchNlpvPlant {
 public:
  /// truths[l], uncertainties[l]: lane l's model (A1, A2 per lane; B, phi_gain, input from
  /// truths[0]) and ΔA (time_varying, frequency from uncertainties[0]).
  BatchNlpvPlant(const std::array<NlpvModel, kLaneWidth>& truths,
                 const std::array<ModelUncertainty, kLaneWidth>& uncertainties, Schedule rho,
                 double dt, PlantIntegrator integrator = PlantIntegrator::RungeKutta4);
  ~BatchNlpvPlant();
  BatchNlpvPlant(const BatchNlpvPlant&) = delete;
  BatchNlpvPlant& operator=(const BatchNlpvPlant&) = delete;

  void reset(const BatchState& x0, double t0);
  /// Advances [t, t + Δt] with u and each lane's ω held; returns x(t + Δt).
  const BatchState& step(const Input& u, const BatchState& omega);
  const BatchState& state() const { return x_; }
  double time() const { return t_; }
  /// w̃ = ẋ − (A_nominal(ρ)x + Bu + Φ(x)) at the current state, per lane (NlpvPlant's).
  BatchState disturbance(const NlpvModel& nominal, const Lanes& rho, const Input& u,
                         const BatchState& omega) const;

 private:
  struct Model;
  std::unique_ptr<Model> model_;
  Schedule rho_;
  double dt_;
  PlantIntegrator integrator_;
  BatchState x_{};
  double t_ = 0;
};

}  // namespace hinfmc::sim
