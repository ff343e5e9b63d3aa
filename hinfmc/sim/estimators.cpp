#include "hinfmc/sim/estimators.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "hinfmc/sim/deterministic_math.hpp"

namespace hinfmc::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// ‖C x − e_j‖ = 0 for some j per row: C selects measured states (what output_matrix() builds
/// and what the filters' conditioning argument below relies on).
void require_selector(const OutputMatrix& C, const char* who) {
  if (C.rows() < 1) throw std::invalid_argument(std::string(who) + " needs a measured output");
  for (Eigen::Index i = 0; i < C.rows(); ++i) {
    Eigen::Index column = 0;
    const double largest = C.row(i).cwiseAbs().maxCoeff(&column);
    if (largest != 1.0 || C(i, column) != 1.0 || C.row(i).cwiseAbs().sum() != 1.0)
      throw std::invalid_argument(std::string(who) + ": C must select measured states");
  }
}

/// K = P⁻Cᵀ S⁻¹ with S = C P⁻ Cᵀ + rI, for a C that selects states, in fixed-size types — the
/// paper EKF's gain. S⁻¹ is Eigen's closed-form inverse of the p×p S (p <= 4). For a positive
/// semidefinite P⁻, S has eigenvalues in [r, λmax(P⁻) + r] and the cofactor inverse loses
/// about log10(1 + λmax(P⁻)/r) digits; but the paper's Euler covariance step can make P⁻
/// indefinite, and then S can be singular or indefinite and the gain explode — which is the
/// paper's filter as printed, and what its reproduction shows (gap 9).
template <int P>
Eigen::Matrix<double, kStates, P> fixed_size_gain(const StateMatrix& P_pred,
                                                  const Eigen::Matrix<double, P, kStates>& Cp,
                                                  double r) {
  const Eigen::Matrix<double, kStates, P> PCt = P_pred * Cp.transpose();
  Eigen::Matrix<double, P, P> S = Cp * PCt;
  S.diagonal().array() += r;
  return PCt * S.inverse();
}

/// Calls f(std::integral_constant<int, p>) for the p = C.rows() measured outputs (1..4), so
/// the Kalman algebra runs in fixed-size types.
template <typename Function>
decltype(auto) with_output_count(const OutputMatrix& C, Function&& f) {
  static_assert(kMaxOutputs == 4, "with_output_count dispatches on p = 1..4");
  switch (C.rows()) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    default:
      return f(std::integral_constant<int, 4>{});
  }
}

GainMatrix kalman_gain(const StateMatrix& P_pred, const OutputMatrix& C, double r) {
  return with_output_count(C, [&](auto p) {
    return GainMatrix(fixed_size_gain<p()>(P_pred, Eigen::Matrix<double, p(), kStates>(C), r));
  });
}

/// θ into (−π, π].
double wrapped(double angle) {
  const double turned = angle - 2 * kPi * std::floor((angle + kPi) / (2 * kPi));
  return turned == -kPi ? kPi : turned;
}

void wrap_angles(State& x) {
  x[0] = wrapped(x[0]);
  x[2] = wrapped(x[2]);
}

void validate(const DiscreteFilterOptions& o, const char* who) {
  if (!(o.noise.q_d >= 0 && o.noise.r > 0 && o.p0 > 0 && std::isfinite(o.noise.q_d) &&
        std::isfinite(o.noise.r) && std::isfinite(o.p0) && o.noise.shape.allFinite() &&
        o.noise.shape.isApprox(o.noise.shape.transpose()) && o.noise.held_variance >= 0 &&
        std::isfinite(o.noise.held_variance)))
    throw std::invalid_argument(std::string(who) +
                                ": q_d >= 0, a finite symmetric shape, r > 0, p0 > 0 and a held "
                                "variance >= 0 required");
}

/// Q_k = Q_d + σ_h² Γ_k Γ_kᵀ (KalmanNoise).
StateMatrix step_covariance(const StateMatrix& Q_d, double held_variance,
                            const StateMatrix& noise_input) {
  if (held_variance == 0) return Q_d;
  return Q_d + held_variance * (noise_input * noise_input.transpose());
}

}  // namespace

StateMatrix propagate_covariance(const StateMatrix& P, const StateMatrix& Phi,
                                 const StateMatrix& Q_d) {
  return Phi * P * Phi.transpose() + Q_d;
}

void joseph_update(State& x, StateMatrix& P, const OutputMatrix& C, double r, const Output& y) {
  with_output_count(C, [&](auto p) {
    const Eigen::Matrix<double, p(), kStates> Cp = C;
    const Eigen::Matrix<double, kStates, p()> K = fixed_size_gain<p()>(P, Cp, r);
    const Eigen::Matrix<double, p(), 1> innovation = Eigen::Matrix<double, p(), 1>(y) - Cp * x;
    x += K * innovation;
    const StateMatrix I_KC = StateMatrix::Identity() - K * Cp;
    P = I_KC * P * I_KC.transpose() + r * (K * K.transpose());
    // The products are symmetric only to rounding, which an update with a small r (P shrinks
    // by up to λmax(P⁻)/r) would let grow relative to P: symmetrize.
    P = 0.5 * (P + P.transpose()).eval();
  });
}

// --- H∞ observer ----------------------------------------------------------------------

HinfObserver::HinfObserver(NlpvModel model, OutputMatrix C, GainMatrix L1, GainMatrix L2, double dt,
                           Prediction prediction)
    : model_(std::move(model)),
      C_(std::move(C)),
      L1_(std::move(L1)),
      L2_(std::move(L2)),
      dt_(dt),
      prediction_(prediction) {
  if (L1_.cols() != C_.rows() || L2_.cols() != C_.rows())
    throw std::invalid_argument("observer gains must be 4 x p with p = rows of C");
}

void HinfObserver::step(const IntervalSchedule& rho, const Input& u, const Output& y_next) {
  const State predicted = predict(model_, prediction_, dt_, rho, x_hat_, u);
  const Output innovation = y_next - C_ * predicted;
  x_hat_ = predicted + dt_ * (((1.0 - rho.start) * L1_ + rho.start * L2_) * innovation);
}

// --- the paper's EKF ------------------------------------------------------------------

PaperExtendedKalmanFilter::PaperExtendedKalmanFilter(NlpvModel model, OutputMatrix C, double dt,
                                                     PaperEkfOptions options)
    : model_(std::move(model)), C_(std::move(C)), dt_(dt), options_(options) {
  if (!(options_.q > 0 && options_.r > 0 && options_.p0 > 0 && options_.p_max > 0 &&
        options_.clip > 0))
    throw std::invalid_argument("EKF q, r, p0, p_max and clip must be > 0");
  require_selector(C_, "the paper's EKF");
}

void PaperExtendedKalmanFilter::reset(const State& x_hat0, const Output& /*y0*/) {
  x_hat_ = x_hat0;
  P_ = options_.p0 * StateMatrix::Identity();
}

StateMatrix PaperExtendedKalmanFilter::jacobian(const State& x_hat, double rho) const {
  return model_.A(rho) + StateMatrix((0.1 * x_hat.array().cos()).matrix().asDiagonal());
}

State PaperExtendedKalmanFilter::predict(const State& x_hat, double rho) const {
  return x_hat + dt_ * (model_.A(rho) * x_hat + model_.phi(x_hat));
}

void PaperExtendedKalmanFilter::step(const IntervalSchedule& schedule,
                                     const Input& /*u: eq. 31 has no Bu*/, const Output& y_next) {
  const double rho = schedule.start;
  const StateMatrix F = jacobian(x_hat_, rho);
  x_hat_ = predict(x_hat_, rho);
  P_ = P_ + dt_ * (F * P_ + P_ * F.transpose() + options_.q * StateMatrix::Identity());

  // Eq. (34): the plain update (I − KC)P⁻, not Joseph's, as printed.
  const GainMatrix K = kalman_gain(P_, C_, options_.r);
  x_hat_ += K * (y_next - C_ * x_hat_);
  P_ = (StateMatrix::Identity() - K * C_) * P_;

  x_hat_ = x_hat_.cwiseMax(-options_.clip).cwiseMin(options_.clip);
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  const double largest = P_.diagonal().maxCoeff();
  if (largest > options_.p_max) P_ *= options_.p_max / largest;
}

// --- discrete EKF ---------------------------------------------------------------------

DiscreteExtendedKalmanFilter::DiscreteExtendedKalmanFilter(NlpvModel model, OutputMatrix C,
                                                           double dt, DiscreteFilterOptions options)
    : model_(std::move(model)),
      C_(std::move(C)),
      dt_(dt),
      options_(options),
      Q_d_(options_.noise.Q_d()) {
  validate(options_, "the discrete EKF");
  require_selector(C_, "the discrete EKF");
}

void DiscreteExtendedKalmanFilter::reset(const State& x_hat0, const Output& /*y0*/) {
  x_hat_ = x_hat0;
  P_ = options_.p0 * StateMatrix::Identity();
}

StateMatrix DiscreteExtendedKalmanFilter::transition(const State& x_hat, double rho) const {
  return StateMatrix::Identity() + dt_ * (model_.A(rho) + model_.phi_jacobian(x_hat));
}

void DiscreteExtendedKalmanFilter::step(const IntervalSchedule& rho, const Input& u,
                                        const Output& y_next) {
  if (options_.prediction == Prediction::Euler) {
    // transition() and the model's derivative, sharing one sine–cosine per state.
    State sin_x, cos_x;
    for (int j = 0; j < kStates; ++j) ::sincos(x_hat_[j], &sin_x[j], &cos_x[j]);
    const StateMatrix A = model_.A(rho.start);
    const State a = model_.phi_weights();
    StateMatrix Phi = dt_ * A;
    Phi.diagonal() += State::Ones() + dt_ * a.cwiseProduct(cos_x);
    x_hat_ += dt_ * (A * x_hat_ + model_.B * u + a.cwiseProduct(sin_x));
    // Euler's noise input is ΔtS, S the driven rows (built only for a held noise).
    const double held = options_.noise.held_variance;
    P_ = propagate_covariance(
        P_, Phi,
        held == 0 ? Q_d_
                  : step_covariance(
                        Q_d_, held,
                        dt_ * StateMatrix(driven_rows(model_.input, State::Ones()).asDiagonal())));
  } else {
    const LinearizedPrediction map =
        linearize_prediction(model_, options_.prediction, dt_, rho, x_hat_, u);
    x_hat_ = map.x;
    P_ = propagate_covariance(P_, map.transition,
                              step_covariance(Q_d_, options_.noise.held_variance, map.noise_input));
  }
  joseph_update(x_hat_, P_, C_, options_.noise.r, y_next);
  if (options_.wrap_angles) wrap_angles(x_hat_);
}

// --- adaptive EKF ---------------------------------------------------------------------

AdaptiveExtendedKalmanFilter::AdaptiveExtendedKalmanFilter(NlpvModel model, OutputMatrix C,
                                                           double dt, AdaptiveFilterOptions options)
    : model_(std::move(model)), C_(std::move(C)), dt_(dt), options_(options) {
  validate(options_.filter, "the adaptive EKF");
  require_selector(C_, "the adaptive EKF");
  if (options_.window < 2) throw std::invalid_argument("the adaptive EKF: window >= 2 required");
}

void AdaptiveExtendedKalmanFilter::reset(const State& x_hat0, const Output& /*y0*/) {
  x_hat_ = x_hat0;
  P_ = options_.filter.p0 * StateMatrix::Identity();
  Q_ = options_.filter.noise.Q_d();
  floor_ = StateMatrix::Zero();
  adapted_ = false;
  corrections_.clear();
  next_ = 0;
}

void AdaptiveExtendedKalmanFilter::step(const IntervalSchedule& rho, const Input& u,
                                        const Output& y_next) {
  const LinearizedPrediction map =
      linearize_prediction(model_, options_.filter.prediction, dt_, rho, x_hat_, u);
  const KalmanNoise& noise = options_.filter.noise;
  // The initial Q is the options' (with its held part); the estimate Q̂ replaces all of it.
  const StateMatrix Q =
      adapted_ ? Q_ : step_covariance(noise.Q_d(), noise.held_variance, map.noise_input);
  if (!adapted_) floor_ = kAdaptiveQFloor * Q;
  const StateMatrix propagated = map.transition * P_ * map.transition.transpose();  // ΦP_{k−1}Φᵀ
  x_hat_ = map.x;
  P_ = propagated + Q;
  const State predicted = x_hat_;
  joseph_update(x_hat_, P_, C_, noise.r, y_next);
  const State correction = x_hat_ - predicted;  // Kν
  if (options_.filter.wrap_angles) wrap_angles(x_hat_);
  // The window: the last N corrections, summed in ring order from the oldest, so the
  // estimate is the same bits however many steps came before.
  const auto window = static_cast<std::size_t>(options_.window);
  if (corrections_.size() < window) {
    corrections_.push_back(correction);
  } else {
    corrections_[next_] = correction;
  }
  next_ = (next_ + 1) % window;
  if (corrections_.size() < window) return;
  StateMatrix C_dx = StateMatrix::Zero();
  for (std::size_t i = 0; i < window; ++i) {
    const State& dx = corrections_[(next_ + i) % window];
    C_dx += dx * dx.transpose();
  }
  C_dx /= static_cast<double>(window);
  StateMatrix Q_hat = C_dx + P_ - propagated;
  Q_hat = 0.5 * (Q_hat + Q_hat.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<StateMatrix> eigen(Q_hat);
  Q_ = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).asDiagonal() *
           eigen.eigenvectors().transpose() +
       floor_;
  adapted_ = true;
}

// --- IMM ------------------------------------------------------------------------------

InteractingMultipleModelFilter::InteractingMultipleModelFilter(OutputMatrix C, double dt,
                                                               ImmOptions options)
    : C_(std::move(C)), dt_(dt), options_(std::move(options)) {
  validate(options_.filter, "the IMM filter");
  require_selector(C_, "the IMM filter");
  const auto m = static_cast<Eigen::Index>(options_.models.size());
  if (m < 1 || options_.transition.rows() != m || options_.transition.cols() != m ||
      options_.initial.size() != m || (options_.transition.array() < 0).any() ||
      (options_.initial.array() < 0).any() ||
      ((options_.transition.rowwise().sum().array() - 1).abs() > 1e-12).any() ||
      std::abs(options_.initial.sum() - 1) > 1e-12)
    throw std::invalid_argument(
        "the IMM filter: M >= 1 models, an M x M stochastic transition matrix and initial "
        "mode probabilities summing to 1 required");
}

void InteractingMultipleModelFilter::reset(const State& x_hat0, const Output& /*y0*/) {
  const std::size_t m = options_.models.size();
  x_.assign(m, x_hat0);
  P_.assign(m, options_.filter.p0 * StateMatrix::Identity());
  mu_ = options_.initial;
  x_hat_ = x_hat0;
}

void InteractingMultipleModelFilter::step(const IntervalSchedule& rho, const Input& u,
                                          const Output& y_next) {
  const std::size_t m = options_.models.size();
  const KalmanNoise& noise = options_.filter.noise;
  // Mixing.
  const Eigen::VectorXd c_bar = options_.transition.transpose() * mu_;
  std::vector<State> x0(m);
  std::vector<StateMatrix> P0(m);
  std::vector<double> weight(m);  // μ_{i|j} of the mode j being mixed
  for (std::size_t j = 0; j < m; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    x0[j] = State::Zero();
    for (std::size_t i = 0; i < m; ++i) {
      weight[i] = c_bar[jj] > 0 ? options_.transition(static_cast<Eigen::Index>(i), jj) *
                                      mu_[static_cast<Eigen::Index>(i)] / c_bar[jj]
                                : (i == j ? 1.0 : 0.0);
      x0[j] += weight[i] * x_[i];
    }
    P0[j] = StateMatrix::Zero();
    for (std::size_t i = 0; i < m; ++i) {
      const State d = x_[i] - x0[j];
      P0[j] += weight[i] * (P_[i] + d * d.transpose());
    }
  }
  // Each mode's EKF step, and its innovation's log-likelihood.
  Eigen::VectorXd log_likelihood(static_cast<Eigen::Index>(m));
  const Eigen::Index p = C_.rows();
  for (std::size_t j = 0; j < m; ++j) {
    const LinearizedPrediction map =
        linearize_prediction(options_.models[j], options_.filter.prediction, dt_, rho, x0[j], u);
    State x = map.x;
    StateMatrix P = propagate_covariance(
        P0[j], map.transition, step_covariance(noise.Q_d(), noise.held_variance, map.noise_input));
    const Eigen::MatrixXd S =
        Eigen::MatrixXd(C_ * P * C_.transpose()) + noise.r * Eigen::MatrixXd::Identity(p, p);
    const Eigen::VectorXd innovation = y_next - C_ * x;
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    const Eigen::VectorXd whitened = llt.matrixL().solve(innovation);
    double log_det = 0;
    for (Eigen::Index i = 0; i < p; ++i) log_det += 2 * deterministic_log(llt.matrixLLT()(i, i));
    log_likelihood[static_cast<Eigen::Index>(j)] =
        -0.5 *
        (whitened.squaredNorm() + log_det + static_cast<double>(p) * deterministic_log(2 * kPi));
    joseph_update(x, P, C_, noise.r, y_next);
    if (options_.filter.wrap_angles) wrap_angles(x);
    x_[j] = x;
    P_[j] = P;
  }
  // Mode probabilities: μ_j ∝ Λ_j c̄_j, in logarithms scaled by the largest log(Λ_j c̄_j) of the
  // modes with c̄_j > 0 (a mode no transition reaches keeps 0), so the largest term is 1 and
  // the sum cannot underflow.
  Eigen::VectorXd log_weight(static_cast<Eigen::Index>(m));
  double largest = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < m; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    log_weight[jj] = c_bar[jj] > 0 ? log_likelihood[jj] + deterministic_log(c_bar[jj])
                                   : -std::numeric_limits<double>::infinity();
    largest = std::max(largest, log_weight[jj]);
  }
  double total = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    mu_[jj] = std::isfinite(log_weight[jj]) ? deterministic_exp(log_weight[jj] - largest) : 0.0;
    total += mu_[jj];
  }
  mu_ /= total;
  x_hat_ = State::Zero();
  for (std::size_t j = 0; j < m; ++j) x_hat_ += mu_[static_cast<Eigen::Index>(j)] * x_[j];
}

// --- UKF ------------------------------------------------------------------------------

SigmaPointWeights::SigmaPointWeights(const UnscentedOptions& o) {
  const double n = kStates;
  const double lambda = o.alpha * o.alpha * (n + o.kappa) - n;
  spread = std::sqrt(n + lambda);
  mean0 = lambda / (n + lambda);
  covariance0 = mean0 + 1 - o.alpha * o.alpha + o.beta;
  other = 1 / (2 * (n + lambda));
}

UnscentedKalmanFilter::UnscentedKalmanFilter(NlpvModel model, OutputMatrix C, double dt,
                                             UnscentedOptions options)
    : model_(std::move(model)),
      C_(std::move(C)),
      dt_(dt),
      options_(options),
      weights_(options_),
      Q_d_(options_.filter.noise.Q_d()) {
  validate(options_.filter, "the UKF");
  require_selector(C_, "the UKF");
  if (!(options_.alpha > 0 && options_.alpha <= 1 && options_.beta >= 0 &&
        kStates + options_.kappa > 0))
    throw std::invalid_argument("the UKF needs 0 < alpha <= 1, beta >= 0 and n + kappa > 0");
}

void UnscentedKalmanFilter::reset(const State& x_hat0, const Output& /*y0*/) {
  x_hat_ = x_hat0;
  P_ = options_.filter.p0 * StateMatrix::Identity();
}

bool UnscentedKalmanFilter::predict(const IntervalSchedule& schedule, const Input& u, State& mean,
                                    StateMatrix& covariance) const {
  if (options_.filter.prediction != Prediction::Euler) {
    const Prediction p = options_.filter.prediction;
    return unscented_deviations(
        P_, weights_, sim::predict(model_, p, dt_, schedule, x_hat_, u),
        [&](const State& offset) {
          return predict_deviation(model_, p, dt_, schedule, x_hat_, offset, u);
        },
        mean, covariance);
  }
  const double rho = schedule.start;
  // The sigma points χ_{±i} = x̂ ± s_i through the Euler map F(χ) = χ + Δt(Aχ + Bu + a sin χ),
  // taken apart: F(χ_{±i}) − F(x̂) = ±o_i + e_i with
  //   o_i = s_i + Δt(A s_i + a cos x̂ ∘ sin s_i)   (odd in s_i)
  //   e_i = Δt a sin x̂ ∘ (cos s_i − 1)             (even in s_i; cos s − 1 = −2 sin²(s/2))
  // by sin(x ± s) = sin x cos s ± cos x sin s. This is unscented_transform() of F exactly
  // (tested), with 4 + 10 sine–cosine pairs instead of 36 sines (s_i is a column of a
  // lower-triangular factor) and no cancellation in the deviations.
  const Eigen::LLT<StateMatrix> cholesky(P_);
  if (cholesky.info() != Eigen::Success) return false;
  const SigmaPointWeights& w = weights_;
  const StateMatrix S = w.spread * StateMatrix(cholesky.matrixL());
  const StateMatrix A = model_.A(rho);
  const StateMatrix AS = A * S;
  const State a = model_.phi_weights();
  State sin_x, cos_x;
  for (int j = 0; j < kStates; ++j) ::sincos(x_hat_[j], &sin_x[j], &cos_x[j]);
  StateMatrix odd, even;
  for (int i = 0; i < kStates; ++i)
    for (int j = 0; j < kStates; ++j) {
      const double s = S(j, i);
      double sin_s = 0, half_sin = 0, half_cos = 1;
      if (s != 0) {
        ::sincos(0.5 * s, &half_sin, &half_cos);
        sin_s = 2 * half_sin * half_cos;
      }
      odd(j, i) = s + dt_ * (AS(j, i) + a[j] * cos_x[j] * sin_s);
      even(j, i) = -2 * dt_ * a[j] * sin_x[j] * half_sin * half_sin;
    }
  const State center = x_hat_ + dt_ * (A * x_hat_ + model_.B * u + a.cwiseProduct(sin_x));
  const State shift = (2 * w.other) * even.rowwise().sum();  // x̄ − F(x̂)
  const StateMatrix centred_even = even.colwise() - shift;
  mean = center + shift;
  covariance = w.covariance0 * shift * shift.transpose() +
               (2 * w.other) * (odd * odd.transpose() + centred_even * centred_even.transpose());
  return true;
}

void UnscentedKalmanFilter::step(const IntervalSchedule& rho, const Input& u,
                                 const Output& y_next) {
  // Γ_k of the held noise at x̂, as the EKF's (before x̂ moves).
  const StateMatrix Q_k =
      options_.filter.noise.held_variance == 0
          ? Q_d_
          : step_covariance(
                Q_d_, options_.filter.noise.held_variance,
                linearize_prediction(model_, options_.filter.prediction, dt_, rho, x_hat_, u)
                    .noise_input);
  State predicted;
  StateMatrix P_pred;
  if (!predict(rho, u, predicted, P_pred)) {
    x_hat_.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  P_pred += Q_k;
  x_hat_ = predicted;
  P_ = P_pred;
  joseph_update(x_hat_, P_, C_, options_.filter.noise.r, y_next);
  if (options_.filter.wrap_angles) wrap_angles(x_hat_);
}

// --- direct ---------------------------------------------------------------------------

DirectEstimator::DirectEstimator(OutputMatrix C, double dt) : C_(std::move(C)), dt_(dt) {
  require_selector(C_, "the direct estimator");
  measured_by_.setConstant(-1);
  rate_of_.setConstant(-1);
  for (Eigen::Index row = 0; row < C_.rows(); ++row) {
    Eigen::Index state = 0;
    C_.row(row).maxCoeff(&state);
    measured_by_[state] = static_cast<int>(row);
  }
  // State layout [θ1, θ̇1, θ2, θ̇2]: the rate of angle j is state j + 1.
  for (int angle : {0, 2})
    if (measured_by_[angle] >= 0 && measured_by_[angle + 1] < 0)
      rate_of_[angle + 1] = measured_by_[angle];
}

void DirectEstimator::reset(const State& x_hat0, const Output& y0) {
  x_hat_ = x_hat0;
  y_previous_ = y0;
}

void DirectEstimator::step(const IntervalSchedule& /*rho*/, const Input& /*u*/,
                           const Output& y_next) {
  for (int j = 0; j < kStates; ++j) {
    if (measured_by_[j] >= 0)
      x_hat_[j] = y_next[measured_by_[j]];
    else if (rate_of_[j] >= 0)
      x_hat_[j] = (y_next[rate_of_[j]] - y_previous_[rate_of_[j]]) / dt_;
  }
  y_previous_ = y_next;
}

}  // namespace hinfmc::sim
