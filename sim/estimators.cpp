#include "sim/estimators.hpp"

#include <Eigen/Cholesky>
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

void ExtendedKalmanFilter::step(double /*t*/, double rho, const Input& u, const Output& /*y_now*/,
                                const Output& y_next) {
  const StateMatrix F = jacobian(x_hat_, rho);
  const State x_pred = predict(x_hat_, rho, u);
  const StateMatrix P_pred =
      P_ + dt_ * (F * P_ + P_ * F.transpose() + options_.q * StateMatrix::Identity());

  using OutputSquare =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxOutputs, kMaxOutputs>;
  const Eigen::Index p = C_.rows();
  const OutputSquare S = C_ * P_pred * C_.transpose() + options_.r * OutputSquare::Identity(p, p);
  // K = P⁻Cᵀ S⁻¹, through a Cholesky solve of S Kᵀ = C P⁻ (S is symmetric positive definite).
  const GainMatrix K = S.llt().solve(C_ * P_pred).transpose();
  x_hat_ = x_pred + K * (y_next - C_ * x_pred);
  P_ = (StateMatrix::Identity() - K * C_) * P_pred;

  x_hat_ = x_hat_.cwiseMax(-options_.clip).cwiseMin(options_.clip);
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  const double largest = P_.diagonal().maxCoeff();
  if (largest > options_.p_max) P_ *= options_.p_max / largest;
}

}  // namespace hinfmc::sim
