#pragma once
// State estimators behind one small interface, all built on the nominal NLPV model.
//
// Time-stepping convention (one call per sample interval [t_k, t_{k+1}]):
//   step(t_k, ρ_k, u_k, y_k, y_{k+1}) takes x̂_k to x̂_{k+1}.
// The H∞ observer is a continuous-time observer discretized by forward Euler and uses the
// measurement at the start of the interval; the EKF predicts over the interval and
// corrects with the measurement at its end (the usual predict/update order).
//
// Estimators have no names here: sim/ knows nothing of campaigns; the results vocabulary
// (vocabulary/estimators.hpp) names them, and study/trial.cpp builds them.
//
// Thread safety: an estimator holds its own mutable state; use one per thread.
#include <string>
#include <vector>

#include "sim/nlpv_model.hpp"

namespace hinfmc::sim {

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual void reset(const State& x_hat0) = 0;
  virtual void step(double t, double rho, const Input& u, const Output& y_now,
                    const Output& y_next) = 0;
  virtual const State& estimate() const = 0;
};

/// Polytopic H∞ observer (paper eq. 4, 30): x̂̇ = A(ρ)x̂ + Φ(x̂) + Bu + L(ρ)(y − Cx̂) with
/// L(ρ) = (1 − ρ)L₁ + ρL₂, discretized by forward Euler at Δt:
///   x̂_{k+1} = x̂_k + Δt [A(ρ_k)x̂_k + Φ(x̂_k) + Bu_k + L(ρ_k)(y_k − Cx̂_k)].
/// Euler is the scheme the disk-region LMI certifies (eigenvalues of I + Δt(Aᵢ − LᵢC)
/// inside the unit circle). Gains must come from a certified synthesis.
class HinfObserver final : public Estimator {
 public:
  HinfObserver(NlpvModel model, OutputMatrix C, GainMatrix L1, GainMatrix L2, double dt);
  void reset(const State& x_hat0) override { x_hat_ = x_hat0; }
  void step(double t, double rho, const Input& u, const Output& y_now,
            const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }

 private:
  NlpvModel model_;
  OutputMatrix C_;
  GainMatrix L1_, L2_;
  double dt_;
  State x_hat_ = State::Zero();
};

enum class EkfVariant {
  /// §3.5 as printed: prediction x̂ + Δt(A(ρ)x̂ + Φ(x̂)) without Bu (eq. 31), Jacobian
  /// A(ρ) + 0.1·diag(cos x̂) whatever Φ's gain (eq. 32).
  Paper,
  /// The EKF of the model it runs: Bu in the prediction, Jacobian A(ρ) + ∂Φ/∂x.
  Consistent,
};

struct EkfOptions {
  EkfVariant variant = EkfVariant::Paper;
  double q = 0.005;      ///< Q = q I (paper)
  double r = 0.005;      ///< R = r I (paper)
  double p0 = 1.0;       ///< P₀ = p0 I; not given in the paper: x̂₀ − x₀ = 1 per state
  double p_max = 100.0;  ///< covariance bound: max diagonal entry of P (see step())
  double clip = 3.14159265358979323846;  ///< x̂ clipped to [−clip, clip] (paper: π)
};

/// Extended Kalman filter of §3.5, continuous-discrete with Euler steps:
///   predict  x̂⁻ = x̂ + Δt f̂(x̂, u),  P⁻ = P + Δt(F P + P Fᵀ + Q)          (eq. 31–33)
///   correct  K = P⁻Cᵀ(CP⁻Cᵀ + R)⁻¹,  x̂ = x̂⁻ + K(y_{k+1} − Cx̂⁻),  P = (I − KC)P⁻ (eq. 34)
///   guard    x̂ clipped elementwise to [−clip, clip];  P symmetrized, and scaled by
///            p_max / max diag(P) when its largest variance exceeds p_max — a uniform
///            scaling keeps P positive semi-definite and bounds every entry by p_max.
class ExtendedKalmanFilter final : public Estimator {
 public:
  ExtendedKalmanFilter(NlpvModel model, OutputMatrix C, double dt, EkfOptions options = {});
  void reset(const State& x_hat0) override;
  void step(double t, double rho, const Input& u, const Output& y_now,
            const Output& y_next) override;
  const State& estimate() const override { return x_hat_; }
  const StateMatrix& covariance() const { return P_; }
  /// The linearization F used by the prediction at x̂ and ρ (eq. 32 for Paper).
  StateMatrix jacobian(const State& x_hat, double rho) const;
  /// The predicted state x̂⁻ (eq. 31 for Paper).
  State predict(const State& x_hat, double rho, const Input& u) const;
  /// K = P⁻Cᵀ(C P⁻ Cᵀ + rI)⁻¹ for the predicted covariance P⁻ (see estimators.cpp).
  GainMatrix kalman_gain(const StateMatrix& P_pred) const;

 private:
  NlpvModel model_;
  OutputMatrix C_;
  double dt_;
  EkfOptions options_;
  State x_hat_ = State::Zero();
  StateMatrix P_ = StateMatrix::Identity();
};

}  // namespace hinfmc::sim
