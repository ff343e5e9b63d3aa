// The log-det barrier of an LmiProblem, the function whose minimizers trace the central path:
//
//   φ_τ(x) = cᵀx − τ Σ_k log det G_k(x),   G_k(x) = −F_k(x) − m_k I,
//
// with m_k = margin for strict blocks and 0 otherwise, and barrier weight τ > 0. The domain is
// {x : G_k(x) ≻ 0 for all k}. With L_k L_kᵀ = G_k (Cholesky), R_k = L_k⁻¹, W_k = G_k⁻¹ = R_kᵀR_k
// and V_kj = R_k F_kj R_kᵀ:
//
//   ∂φ/∂x_j      = c_j + τ Σ_k tr(W_k F_kj)           = c_j + τ Σ_k tr(V_kj)
//   ∂²φ/∂x_i∂x_j = τ Σ_k tr(W_k F_ki W_k F_kj)        = τ Σ_k ⟨V_ki, V_kj⟩_F
//
// (the Hessian is the SDP "Schur complement" matrix; it is formed as a Gram matrix per block).
// At a minimizer x(τ), Z_k = τ W_k ⪰ 0 is dual feasible up to the gradient residual and the
// duality gap is τ Σ_k size_k, which is what the path-following solver drives to zero.
//
// Thread safety: an instance caches the factorizations of the last point; use one instance per
// thread.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "synthesis/lmi.hpp"

namespace hinfmc::synthesis {

class LogDetBarrier {
 public:
  /// `lmi` must outlive the barrier. `margin` >= 0 shifts the strict blocks.
  LogDetBarrier(const LmiProblem& lmi, double margin);

  /// Loads x: factors every G_k(x). Returns false when some G_k(x) is not positive definite
  /// (x outside the domain); the other accessors then must not be called.
  bool SetPoint(const Eigen::VectorXd& x);

  /// Σ_k log det G_k(x) at the loaded point.
  double LogDet() const { return log_det_; }
  /// φ_τ at the loaded point.
  double Value(double tau) const;
  /// ∇φ_τ at the loaded point.
  Eigen::VectorXd Gradient(double tau) const;
  /// ∇²φ_τ at the loaded point (dense, symmetric).
  Eigen::MatrixXd Hessian(double tau) const;

  /// Σ_k size_k: the duality gap of an exact central point is τ times this.
  int barrier_degree() const { return degree_; }
  const Eigen::VectorXd& objective() const { return c_; }
  const Eigen::VectorXd& point() const { return x_; }

 private:
  const LmiProblem& lmi_;
  double margin_;
  Eigen::VectorXd c_;
  int degree_ = 0;
  Eigen::VectorXd x_;
  double log_det_ = 0.0;
  std::vector<Eigen::MatrixXd> R_;  // R_k = L_k⁻¹ (lower triangular), per block.
};

}  // namespace hinfmc::synthesis
