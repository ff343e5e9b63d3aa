#pragma once
// State estimators behind one small interface, all built on the nominal NLPV model.
//
// Information pattern (DESIGN.md §11), the same for every estimator: x̂₀ is the scenario's
// prior; for k >= 1, x̂_k is a function of the prior, u_0..u_{k−1}, ρ_0..ρ_{k−1} and the
// measurements y_0..y_k — the "filtered" pattern, in which x̂ = y is a legitimate
// estimate. The interface enforces it: reset() receives y_0, and step() takes x̂_k to
// x̂_{k+1} given the measurement y_{k+1} at the end of the interval [t_k, t_{k+1}] and
// nothing later; an estimator that needs earlier measurements keeps them itself.
//
// Every model-based estimator predicts over the interval with the nominal model, by forward
// Euler x̄ = x̂ + Δt f(x̂, ρ_k, u_k), f(x) = A(ρ)x + Bu + Φ(x) (the discretization the disk LMI
// certifies, and the default here), by the nlpv plant's RK4 step, or by the exact
// discretization of the linear part (sim/prediction.hpp); then it corrects with y_{k+1}.
//
// Estimators have no names here: sim/ knows nothing of campaigns; the results vocabulary
// (vocabulary/estimator_table.hpp) names them, and each one's plan in estimators/ builds
// it from the campaign's settings.
//
// Thread safety: an estimator holds its own mutable state; use one per thread.
#include <Eigen/Cholesky>
#include <vector>

#include "hinfmc/sim/nlpv_model.hpp"
#include "hinfmc/sim/prediction.hpp"

namespace hinfmc::sim {

class Estimator {
 public:
  virtual ~Estimator() = default;
  /// Starts from the prior x̂₀ with the first measurement y₀ available.
  virtual void reset(const State& x_hat0, const Output& y0) = 0;
  /// x̂_k → x̂_{k+1}: ρ over the interval (a single ρ is held), u held over it, and
  /// y_next = y_{k+1}.
  virtual void step(const IntervalSchedule& rho, const Input& u, const Output& y_next) = 0;
  virtual const State& estimate() const = 0;
};

/// Polytopic H∞ observer (paper eq. 4, 30): x̂̇ = A(ρ)x̂ + Φ(x̂) + Bu + L(ρ)(y − Cx̂) with
/// L(ρ) = (1 − ρ)L₁ + ρL₂, in the "current observer" form of the filtered pattern:
///   x̄ = x̂_k + Δt f(x̂_k, ρ_k, u_k),   x̂_{k+1} = x̄ + Δt L(ρ_k)(y_{k+1} − C x̄).
/// Both steps are forward Euler steps of the continuous observer (model flow, then output
/// injection). Its linear error map is (I − ΔtL(ρ)C)(I + ΔtA(ρ)) = I + Δt(A − LC) − Δt²LCA;
/// the disk LMI certifies ‖I + Δt(A − LC)‖_P <= r·Δt, and model/design.cpp certifies the
/// remainder on top of it (DiscreteErrorBound). Gains must come from a certified synthesis.
/// With `prediction` rk4 or exact, x̄ is that prediction instead (the certificate above is
/// for the Euler form only).
class HinfObserver final : public Estimator {
 public:
  HinfObserver(NlpvModel model, OutputMatrix C, GainMatrix L1, GainMatrix L2, double dt,
               Prediction prediction = Prediction::Euler);
  void reset(const State& x_hat0, const Output& /*y0*/) override { x_hat_ = x_hat0; }
  void step(const IntervalSchedule& rho, const Input& u, const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }

 private:
  NlpvModel model_;
  OutputMatrix C_;
  GainMatrix L1_, L2_;
  double dt_;
  Prediction prediction_;
  State x_hat_ = State::Zero();
};

/// The EKF of the paper's §3.5 exactly as printed — for the reproduction only.
struct PaperEkfOptions {
  double q = 0.005;      ///< Q = q I in the Euler covariance step (paper)
  double r = 0.005;      ///< R = r I (paper)
  double p0 = 1.0;       ///< P₀ = p0 I; not given in the paper: x̂₀ − x₀ = 1 per state
  double p_max = 100.0;  ///< covariance bound: max diagonal entry of P (see step())
  double clip = 3.14159265358979323846;  ///< x̂ clipped to [−clip, clip] (paper: π)
};

/// Extended Kalman filter of §3.5, continuous-discrete with Euler steps, as printed:
///   predict  x̂⁻ = x̂ + Δt(A(ρ)x̂ + Φ(x̂))  (eq. 31: no Bu),  F = A(ρ) + 0.1·diag(cos x̂)
///            (eq. 32: 0.1 whatever Φ's gain),  P⁻ = P + Δt(F P + P Fᵀ + qI)   (eq. 33)
///   correct  K = P⁻Cᵀ(CP⁻Cᵀ + rI)⁻¹,  x̂ = x̂⁻ + K(y_{k+1} − Cx̂⁻),  P = (I − KC)P⁻ (eq. 34)
///   guard    x̂ clipped elementwise to [−clip, clip] — rates included, so a clipped
///            estimate can never reach the divergence threshold; P symmetrized, and scaled
///            by p_max / max diag(P) when its largest variance exceeds p_max.
/// The Euler covariance step does not preserve positive semidefiniteness (DESIGN.md §11):
/// with angles-only measurement and a small q, P⁻ turns indefinite within a few steps.
class PaperExtendedKalmanFilter final : public Estimator {
 public:
  PaperExtendedKalmanFilter(NlpvModel model, OutputMatrix C, double dt,
                            PaperEkfOptions options = {});
  void reset(const State& x_hat0, const Output& y0) override;
  void step(const IntervalSchedule& rho, const Input& u, const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }
  const StateMatrix& covariance() const { return P_; }
  /// The linearization F of eq. (32) at x̂ and ρ.
  StateMatrix jacobian(const State& x_hat, double rho) const;
  /// The predicted state x̂⁻ of eq. (31).
  State predict(const State& x_hat, double rho) const;

 private:
  NlpvModel model_;
  OutputMatrix C_;
  double dt_;
  PaperEkfOptions options_;
  State x_hat_ = State::Zero();
  StateMatrix P_ = StateMatrix::Identity();
};

/// Per-step noise covariances of the discrete filters: x_{k+1} = F(x_k) + w_k with
/// w_k ~ N(0, Q_k), Q_k = q_d·shape + σ_h² Γ_k Γ_kᵀ, and y_k = Cx_k + v_k with
/// v_k ~ N(0, r I); Γ_k = ∂x⁺/∂ω is the prediction's noise input (sim/prediction.hpp), which
/// maps a noise held over the interval, as the nlpv plant holds ω, through the step. The
/// study resolves them from its noise model ("matched", "paper", "tuned"; README, "Noise
/// models").
struct KalmanNoise {
  double q_d = 2.5e-9;  ///< Δt²σ_ω² for the paper's σ_ω = 5·10⁻³ and Δt = 0.01
  /// Q_d / q_d, symmetric positive semidefinite: I, or the structure of a noise that enters
  /// the acceleration rows only (the multibody plant's matched noise).
  StateMatrix shape = StateMatrix::Identity();
  double r = 9e-6;  ///< σ_v² for the paper's σ_v = 3·10⁻³
  /// σ_h²: the variance of a noise held over the interval and mapped through Γ_k (the matched
  /// noise of the rk4 and exact predictions); 0 for none.
  double held_variance = 0;
  StateMatrix Q_d() const { return q_d * shape; }
};

/// The discrete covariance prediction P⁻ = Φ P Φᵀ + Q_d: a congruence plus a PSD term, so a
/// symmetric positive semidefinite P stays so (up to rounding).
StateMatrix propagate_covariance(const StateMatrix& P, const StateMatrix& Phi,
                                 const StateMatrix& Q_d);
/// The same with Q_d = q_d I.
inline StateMatrix propagate_covariance(const StateMatrix& P, const StateMatrix& Phi, double q_d) {
  return propagate_covariance(P, Phi, StateMatrix(q_d * StateMatrix::Identity()));
}

/// The Kalman update for a C that selects states, in Joseph form:
///   S = CP⁻Cᵀ + rI,  K = P⁻CᵀS⁻¹,  x = x̄ + K(y − Cx̄),  P = (I − KC)P⁻(I − KC)ᵀ + r KKᵀ.
/// x and P enter as the prediction (x̄, P⁻) and leave as the update.
void joseph_update(State& x, StateMatrix& P, const OutputMatrix& C, double r, const Output& y);

struct DiscreteFilterOptions {
  KalmanNoise noise;
  Prediction prediction = Prediction::Euler;
  double p0 = 1.0;  ///< P₀ = p0 I: x̂₀ − x₀ = 1 per state in the paper's scenarios
  bool wrap_angles = false;  ///< wrap θ̂1, θ̂2 into (−π, π] after each update
};

/// The EKF of the model it runs (the default EKF of the study):
///   predict  x̄ = x̂ + Δt f(x̂, ρ, u),  F = A(ρ) + ∂Φ/∂x(x̂),  Φ_d = I + ΔtF (the exact
///            Jacobian of the Euler map),  P⁻ = Φ_d P Φ_dᵀ + Q_k; with the rk4 or exact
///            prediction, x̄ and Φ_d are that map and its Jacobian (sim/prediction.hpp)
///   correct  S = CP⁻Cᵀ + rI,  K = P⁻CᵀS⁻¹,  x̂ = x̄ + K(y_{k+1} − Cx̄),
///            P = (I − KC)P⁻(I − KC)ᵀ + r KKᵀ  (Joseph form)
/// Both covariance steps map symmetric positive semidefinite P to symmetric positive
/// semidefinite P (a congruence plus PSD terms); nothing is clipped or bounded, so a filter
/// that diverges is seen to diverge.
class DiscreteExtendedKalmanFilter final : public Estimator {
 public:
  DiscreteExtendedKalmanFilter(NlpvModel model, OutputMatrix C, double dt,
                               DiscreteFilterOptions options = {});
  void reset(const State& x_hat0, const Output& y0) override;
  void step(const IntervalSchedule& rho, const Input& u, const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }
  const StateMatrix& covariance() const { return P_; }
  /// Φ_d = I + Δt(A(ρ) + ∂Φ/∂x(x̂)).
  StateMatrix transition(const State& x_hat, double rho) const;

 private:
  NlpvModel model_;
  OutputMatrix C_;
  double dt_;
  DiscreteFilterOptions options_;
  StateMatrix Q_d_;
  State x_hat_ = State::Zero();
  StateMatrix P_ = StateMatrix::Identity();
};

/// The adaptive EKF's options: the discrete EKF's, whose Q is only the initial one, and the
/// window of innovations its Q is estimated from.
struct AdaptiveFilterOptions {
  DiscreteFilterOptions filter;
  int window = 50;  ///< N >= 2 innovations
};

/// Innovation-based adaptive estimation (Mehra 1970; Mohamed & Schwarz 1999, "Adaptive Kalman
/// filtering for INS/GPS", J. Geodesy 73, sec. 3): the discrete EKF above, whose process
/// noise covariance is re-estimated at every step by matching the covariance of its own
/// corrections Δx_j = K_j ν_j (ν_j = y_j − Cx̄_j the innovations) over a sliding window of the
/// last N steps. From P⁻_k = Φ_k P_{k−1} Φ_kᵀ + Q and P⁻_k − P_k = K_k S_k K_kᵀ,
///   Q̂_k = Ĉ_Δx + P_k − Φ_k P_{k−1} Φ_kᵀ,   Ĉ_Δx = (1/N) Σ_{j=k−N+1..k} Δx_j Δx_jᵀ,
/// which is Q in expectation for a filter whose innovations have the covariance it predicts,
/// and larger (smaller) where they exceed (fall short of) it. Q̂_k, symmetrized and with its
/// negative eigenvalues set to 0 (a window's estimate can be indefinite) plus a floor of
/// kAdaptiveQFloor times the initial Q (without it, a Q̂ near 0 makes K and the corrections
/// vanish and stays near 0), replaces Q in the next prediction once N corrections exist;
/// before, the options' Q (the initial guess). R
/// stays r I. (The shorter Q̂ = K Ĉ_ν Kᵀ drops P_k − ΦP_{k−1}Φᵀ, which is small only where
/// Φ ≈ I; on an arm's fast modes it is not, and that estimate decays to 0.)
inline constexpr double kAdaptiveQFloor = 1e-2;

class AdaptiveExtendedKalmanFilter final : public Estimator {
 public:
  AdaptiveExtendedKalmanFilter(NlpvModel model, OutputMatrix C, double dt,
                               AdaptiveFilterOptions options = {});
  void reset(const State& x_hat0, const Output& y0) override;
  void step(const IntervalSchedule& rho, const Input& u, const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }
  const StateMatrix& covariance() const { return P_; }
  /// The Q the next prediction uses: the initial Q_d, or Q̂ once the window is full.
  const StateMatrix& process_covariance() const { return Q_; }
  /// Whether Q̂ has replaced the initial Q.
  bool adapted() const { return adapted_; }

 private:
  NlpvModel model_;
  OutputMatrix C_;
  double dt_;
  AdaptiveFilterOptions options_;
  State x_hat_ = State::Zero();
  StateMatrix P_ = StateMatrix::Identity();
  StateMatrix Q_;
  StateMatrix floor_ = StateMatrix::Zero();  ///< kAdaptiveQFloor × the initial Q of a step
  bool adapted_ = false;
  std::vector<State> corrections_;  ///< a ring of the last N Δx = Kν
  std::size_t next_ = 0;            ///< where the next correction goes
};

/// The IMM's options: one model per mode, every mode's discrete EKF options, the Markov
/// switching matrix and the initial mode probabilities.
struct ImmOptions {
  DiscreteFilterOptions filter;   ///< every mode's (P₀, Q, R, prediction, wrapping)
  std::vector<NlpvModel> models;  ///< M >= 1 modes
  Eigen::MatrixXd transition;     ///< π_ij = P(mode j at k+1 | mode i at k); rows sum to 1
  Eigen::VectorXd initial;        ///< μ₀; sums to 1
};

/// The interacting multiple-model filter (Blom & Bar-Shalom 1988; Bar-Shalom, Li &
/// Kirubarajan, "Estimation with Applications to Tracking and Navigation", §11.6.6), with one
/// discrete EKF (above) per mode, each on its own model. Per step, from the modes' (x_i, P_i)
/// and probabilities μ_i:
///   mixing      c̄_j = Σ_i π_ij μ_i,  μ_{i|j} = π_ij μ_i / c̄_j,
///               x0_j = Σ_i μ_{i|j} x_i,  P0_j = Σ_i μ_{i|j} (P_i + (x_i − x0_j)(x_i − x0_j)ᵀ)
///   filtering   each mode's EKF step from (x0_j, P0_j): innovation ν_j, its covariance S_j
///   update      Λ_j = N(ν_j; 0, S_j),  μ_j = Λ_j c̄_j / Σ_l Λ_l c̄_l (in logarithms, with
///               SLEEF's exp and log; the prediction's sin and cos are the C library's, so
///               the numbers replay bit for bit on one build and C library)
///   output      x̂ = Σ_j μ_j x_j
/// With M = 1 it is the discrete EKF (the mixing is the identity).
class InteractingMultipleModelFilter final : public Estimator {
 public:
  InteractingMultipleModelFilter(OutputMatrix C, double dt, ImmOptions options);
  void reset(const State& x_hat0, const Output& y0) override;
  void step(const IntervalSchedule& rho, const Input& u, const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }
  /// μ_j after the last step (μ₀ after reset).
  const Eigen::VectorXd& mode_probabilities() const { return mu_; }

 private:
  OutputMatrix C_;
  double dt_;
  ImmOptions options_;
  std::vector<State> x_;
  std::vector<StateMatrix> P_;
  Eigen::VectorXd mu_;
  State x_hat_ = State::Zero();
};

/// Wan & van der Merwe's scaled sigma-point set (n = 4 states):
///   λ = α²(n + κ) − n,  χ₀ = x̂,  χ_{±i} = x̂ ± √(n + λ)·(column i of chol P),
///   W₀ᵐ = λ/(n + λ),  W₀ᶜ = W₀ᵐ + 1 − α² + β,  W_{±i} = 1/(2(n + λ)).
/// The defaults α = 10⁻³, β = 2 (Gaussian prior), κ = 0 are their usual choice.
struct UnscentedOptions {
  DiscreteFilterOptions filter;
  double alpha = 1e-3;
  double beta = 2.0;
  double kappa = 0.0;
};

struct SigmaPointWeights {
  double spread;  ///< √(n + λ)
  double mean0, covariance0, other;
  explicit SigmaPointWeights(const UnscentedOptions& options);
};

/// unscented_transform() below given g0 = g(mean) and the deviations g(mean + s) − g(mean) as
/// `deviation(s)`, for a map whose deviations have a form without cancellation
/// (predict_deviation()).
template <typename Deviation>
bool unscented_deviations(const StateMatrix& covariance, const SigmaPointWeights& w,
                          const State& g0, const Deviation& deviation, State& g_mean,
                          StateMatrix& g_covariance) {
  const Eigen::LLT<StateMatrix> cholesky(covariance);
  if (cholesky.info() != Eigen::Success) return false;
  const StateMatrix offsets = w.spread * StateMatrix(cholesky.matrixL());
  State deviations[2 * kStates];
  State sum = State::Zero();
  for (int i = 0; i < kStates; ++i) {
    deviations[2 * i] = deviation(State(offsets.col(i)));
    deviations[2 * i + 1] = deviation(State(-offsets.col(i)));
    sum += deviations[2 * i] + deviations[2 * i + 1];
  }
  const State shift = w.other * sum;  // x̄ − g(χ₀), since the weights sum to 1
  StateMatrix spread_sum = StateMatrix::Zero();
  for (const State& d : deviations) spread_sum.noalias() += (d - shift) * (d - shift).transpose();
  g_mean = g0 + shift;
  g_covariance = w.covariance0 * shift * shift.transpose() + w.other * spread_sum;
  return true;
}

/// The scaled unscented transform of g through N(mean, covariance): the sigma-point mean and
/// covariance of g(x). Sums are taken as deviations from g(χ₀), which keeps the large
/// weights of a small α from cancelling digits. Returns false (outputs untouched) when
/// `covariance` has no Cholesky factor.
template <typename Function>
bool unscented_transform(const State& mean, const StateMatrix& covariance,
                         const SigmaPointWeights& w, const Function& g, State& g_mean,
                         StateMatrix& g_covariance) {
  const State g0 = g(mean);
  return unscented_deviations(
      covariance, w, g0, [&](const State& offset) { return State(g(State(mean + offset)) - g0); },
      g_mean, g_covariance);
}

/// Unscented Kalman filter on the same prediction and noise as the discrete EKF:
///   predict  the 2n + 1 sigma points of (x̂, P) through the prediction map F(χ) (Euler:
///            F(χ) = χ + Δt f(χ, ρ, u)):  x̄ = Σ Wᵐ F(χ),  P⁻ = Σ Wᶜ (F(χ) − x̄)(F(χ) − x̄)ᵀ + Q_k,
///            Q_k with the EKF's Γ_k at x̂
///   correct  the measurement y = Cx + v is linear, for which the unscented transform is
///            exact, so the update is the discrete EKF's Joseph-form update with C.
/// On a linear model it equals the discrete EKF (tested to 1e-10). A covariance that is
/// not positive definite (no Cholesky factor) makes the estimate NaN, which the trial
/// reports as divergence.
class UnscentedKalmanFilter final : public Estimator {
 public:
  UnscentedKalmanFilter(NlpvModel model, OutputMatrix C, double dt, UnscentedOptions options = {});
  void reset(const State& x_hat0, const Output& y0) override;
  void step(const IntervalSchedule& rho, const Input& u, const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }
  const StateMatrix& covariance() const { return P_; }
  /// The sigma-point prediction (x̄, P⁻ without Q_k) from the current (x̂, P) —
  /// unscented_transform() of the prediction map, for Euler in closed form (see
  /// estimators.cpp). False when P has no Cholesky factor.
  bool predict(const IntervalSchedule& rho, const Input& u, State& mean,
               StateMatrix& covariance) const;

 private:
  NlpvModel model_;
  OutputMatrix C_;
  double dt_;
  UnscentedOptions options_;
  SigmaPointWeights weights_;
  StateMatrix Q_d_;
  State x_hat_ = State::Zero();
  StateMatrix P_ = StateMatrix::Identity();
};

/// The trivial baseline: no model at all. Each measured state is read from y_k; the rate
/// of a measured angle that is not itself measured (state 1 of angle 0, state 3 of angle 2)
/// is the backward difference (y_k − y_{k−1})/Δt of that angle's measurement (first order,
/// noise std √2·σ_v/Δt); any other unmeasured state keeps the prior. x̂₀ is the prior.
class DirectEstimator final : public Estimator {
 public:
  DirectEstimator(OutputMatrix C, double dt);
  void reset(const State& x_hat0, const Output& y0) override;
  void step(const IntervalSchedule& rho, const Input& u, const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }

 private:
  OutputMatrix C_;
  double dt_;
  /// For each state: the measurement row that reads it, or −1.
  Eigen::Matrix<int, kStates, 1> measured_by_;
  /// For each state: the measurement row of the angle it is the rate of, or −1.
  Eigen::Matrix<int, kStates, 1> rate_of_;
  Output y_previous_;
  State x_hat_ = State::Zero();
};

}  // namespace hinfmc::sim
