#include "sim/estimators.hpp"

#include <Eigen/LU>
#include <stdexcept>

namespace hinfmc::sim {

HinfObserver::HinfObserver(NlpvModel model, OutputMatrix C, GainMatrix L1, GainMatrix L2, double dt)
    : model_(std::move(model)), C_(std::move(C)), L1_(std::move(L1)), L2_(std::move(L2)), dt_(dt) {
  if (L1_.cols() != C_.rows() || L2_.cols() != C_.rows())
    throw std::invalid_argument("observer gains must be 4 x p with p = rows of C");
}

void HinfObserver::step(double /*t*/, double rho, const Input& u, const Output& y_now,
                        const Output& /*y_next*/) {
  const Output innovation = y_now - C_ * x_hat_;
  const State correction = ((1.0 - rho) * L1_ + rho * L2_) * innovation;
  x_hat_ += dt_ * (model_.derivative(x_hat_, rho, u) + correction);
}

ExtendedKalmanFilter::ExtendedKalmanFilter(NlpvModel model, OutputMatrix C, double dt,
                                           EkfOptions options)
    : model_(std::move(model)), C_(std::move(C)), dt_(dt), options_(options) {
  if (!(options_.q > 0 && options_.r > 0 && options_.p0 > 0 && options_.p_max > 0 &&
        options_.clip > 0))
    throw std::invalid_argument("EKF q, r, p0, p_max and clip must be > 0");
  if (C_.rows() < 1) throw std::invalid_argument("EKF needs at least one measured output");
}

void ExtendedKalmanFilter::reset(const State& x_hat0) {
  x_hat_ = x_hat0;
  P_ = options_.p0 * StateMatrix::Identity();
}

StateMatrix ExtendedKalmanFilter::jacobian(const State& x_hat, double rho) const {
  if (options_.variant == EkfVariant::Paper)
    return model_.A(rho) + StateMatrix((0.1 * x_hat.array().cos()).matrix().asDiagonal());
  return model_.A(rho) + model_.phi_jacobian(x_hat);
}

State ExtendedKalmanFilter::predict(const State& x_hat, double rho, const Input& u) const {
  if (options_.variant == EkfVariant::Paper)
    return x_hat + dt_ * (model_.A(rho) * x_hat + model_.phi(x_hat));
  return x_hat + dt_ * model_.derivative(x_hat, rho, u);
}

namespace {

// K = P⁻Cᵀ S⁻¹ with S = C P⁻ Cᵀ + rI, in fixed-size types with Eigen's closed-form inverse of
// the p×p S (p <= 4). A Cholesky solve with the matrix right-hand side C P⁻ goes through
// Eigen's blocked triangular solver even at these sizes and cost more than the rest of the
// EKF step. S is symmetric positive definite with eigenvalues >= r. C selects measured states
// (0/1 rows, ‖C‖₂ = 1) and the diagonal of P is capped at p_max after every step (P⁻ adds
// one step of dt(FP + PFᵀ + qI) to it), so λmax(C P⁻ Cᵀ) <= about 4 p_max and
// cond(S) <= about (4 p_max + r)/r: 8·10⁴ for the defaults, so the cofactor inverse is
// accurate to about 1e-11 relative. A general C would scale that bound by ‖C‖₂².
template <int P>
GainMatrix fixed_size_gain(const StateMatrix& P_pred, const OutputMatrix& C, double r) {
  const Eigen::Matrix<double, P, kStates> Cp = C;
  const Eigen::Matrix<double, P, P> S =
      Cp * P_pred * Cp.transpose() + r * Eigen::Matrix<double, P, P>::Identity();
  const Eigen::Matrix<double, P, kStates> Kt = S.inverse() * (Cp * P_pred);
  return Kt.transpose();
}

}  // namespace

GainMatrix ExtendedKalmanFilter::kalman_gain(const StateMatrix& P_pred) const {
  static_assert(kMaxOutputs == 4, "kalman_gain dispatches on p = 1..4");
  switch (C_.rows()) {
    case 1:
      return fixed_size_gain<1>(P_pred, C_, options_.r);
    case 2:
      return fixed_size_gain<2>(P_pred, C_, options_.r);
    case 3:
      return fixed_size_gain<3>(P_pred, C_, options_.r);
    default:
      return fixed_size_gain<4>(P_pred, C_, options_.r);
  }
}

void ExtendedKalmanFilter::step(double /*t*/, double rho, const Input& u, const Output& /*y_now*/,
                                const Output& y_next) {
  const StateMatrix F = jacobian(x_hat_, rho);
  const State x_pred = predict(x_hat_, rho, u);
  const StateMatrix P_pred =
      P_ + dt_ * (F * P_ + P_ * F.transpose() + options_.q * StateMatrix::Identity());

  const GainMatrix K = kalman_gain(P_pred);
  x_hat_ = x_pred + K * (y_next - C_ * x_pred);
  P_ = (StateMatrix::Identity() - K * C_) * P_pred;

  x_hat_ = x_hat_.cwiseMax(-options_.clip).cwiseMin(options_.clip);
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  const double largest = P_.diagonal().maxCoeff();
  if (largest > options_.p_max) P_ *= options_.p_max / largest;
}

}  // namespace hinfmc::sim
