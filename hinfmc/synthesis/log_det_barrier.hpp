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
// Sparsity: ∂²φ/∂x_i∂x_j can only be nonzero when x_i and x_j appear in a common block (the
// gains Y_i of different vertices never do), so the Hessian is kept in that fixed pattern and
// factored by a sparse Cholesky whose ordering is computed once. The τ-independent parts
// (Σ_k tr(W_k F_kj), the barrier Hessian ∇²(−Σ log det G_k) and its factorization) are computed
// at most once per loaded point, when first asked for, so that they can be shared by every τ
// and by every caller at the same point.
//
// Thread safety: an instance caches the factorizations of the last point (also from const
// member functions); use one instance per thread.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

#include "hinfmc/synthesis/lmi.hpp"

namespace hinfmc::synthesis {

class LogDetBarrier {
 public:
  /// `lmi` must outlive the barrier. `margin` >= 0 shifts the strict blocks.
  LogDetBarrier(const LmiProblem& lmi, double margin);

  /// Loads x: factors every G_k(x). Returns false when some G_k(x) is not positive definite
  /// (x outside the domain); the other accessors then must not be called. Loading the point
  /// that is already loaded costs a comparison and keeps every cached quantity.
  bool SetPoint(const Eigen::VectorXd& x);

  /// Σ_k log det G_k(x) at the loaded point.
  double LogDet() const { return log_det_; }
  /// φ_τ at the loaded point.
  double Value(double tau) const;
  /// ∇φ_τ at the loaded point.
  Eigen::VectorXd Gradient(double tau) const;
  /// ∇²φ_τ at the loaded point (dense, symmetric).
  Eigen::MatrixXd Hessian(double tau) const;

  /// The structural nonzeros of ∇²φ_τ in its lower triangle, column by column (rows ascending
  /// within a column): every diagonal entry and every pair of variables sharing a block.
  const std::vector<int>& hessian_rows() const { return hessian_rows_; }
  const std::vector<int>& hessian_cols() const { return hessian_cols_; }
  /// ∇²(−Σ_k log det G_k) at the loaded point, entry by entry of the pattern above
  /// (∇²φ_τ is τ times this).
  const std::vector<double>& BarrierHessianValues() const;

  /// Newton decrement δ = sqrt(∇φ_τᵀ ∇²φ_τ⁻¹ ∇φ_τ / τ) of the self-concordant φ_τ/τ at the loaded
  /// point; +inf when the Hessian is not numerically positive definite.
  double NewtonDecrement(double tau) const;
  /// ∇²φ_τ⁻¹ v at the loaded point; false (v untouched) when the Hessian is not numerically
  /// positive definite.
  bool SolveHessian(double tau, Eigen::VectorXd& v) const;
  /// The third derivative of the barrier in direction u twice, as a vector:
  /// entry j is D³(−Σ_k log det G_k)[u, u, e_j] = 2 Σ_k tr(W_k F_k(u) W_k F_k(u) W_k F_kj), where
  /// F_k(u) is the linear part of block k. It is what the second derivative of the central path
  /// needs (the path-following predictor).
  Eigen::VectorXd ThirdDerivative(const Eigen::VectorXd& u) const;
  /// At the loaded point taken as the central point x(τ) (c + τ∇B(x) = 0, B the barrier): the
  /// path's derivatives in τ, velocity x' = ∇²B⁻¹c/τ² and acceleration
  /// x'' = −2x'/τ − ∇²B⁻¹D³B[x', x'] (differentiate c + τ∇B(x(τ)) = 0 once and twice). At an
  /// approximately central point they are those of the path through it. False when the
  /// Hessian is not numerically positive definite.
  bool CentralPathDerivatives(double tau, Eigen::VectorXd& velocity,
                              Eigen::VectorXd& acceleration) const;

  /// Σ_k size_k: the duality gap of an exact central point is τ times this.
  int barrier_degree() const { return degree_; }
  const Eigen::VectorXd& objective() const { return c_; }
  const Eigen::VectorXd& point() const { return x_; }

 private:
  // Per block: the slot in the Hessian pattern of every pair (a, b), b <= a, of its terms,
  // stored at a(a+1)/2 + b.
  struct BlockSlots {
    std::vector<int> slots;
  };

  void ComputeTraces() const;
  // Adds Σ_k weight·tr(M_k F_kj) to out(j) for every variable j (M_k symmetric, per block).
  void AddTraces(const std::vector<Eigen::MatrixXd>& M, double weight, Eigen::VectorXd& out) const;
  void ComputeHessian() const;
  void FactorHessian() const;

  const LmiProblem& lmi_;
  double margin_;
  Eigen::VectorXd c_;
  int degree_ = 0;
  std::vector<int> hessian_rows_;
  std::vector<int> hessian_cols_;
  std::vector<BlockSlots> block_slots_;
  std::vector<int> diagonal_slots_;  // Slot of (j, j) for every variable j.

  // The loaded point.
  Eigen::VectorXd x_;
  bool loaded_ = false;
  double log_det_ = 0.0;
  std::vector<Eigen::MatrixXd> R_;  // R_k = L_k⁻¹ (lower triangular), per block.

  // Lazily computed at the loaded point (see the file comment).
  mutable bool have_traces_ = false;
  mutable Eigen::VectorXd traces_;  // Σ_k tr(W_k F_kj).
  mutable bool have_hessian_ = false;
  mutable std::vector<double> hessian_;
  mutable bool have_factor_ = false;
  mutable bool factor_ok_ = false;
  mutable bool factor_dense_ = false;  // A dense fallback is in use: LLT, else pivoted LDLT.
  mutable bool use_ldlt_ = false;
  mutable Eigen::VectorXd jacobi_;              // D⁻¹ᐟ² with D = diag of the barrier Hessian.
  mutable Eigen::SparseMatrix<double> scaled_;  // D⁻¹ᐟ² H D⁻¹ᐟ², lower triangle, fixed pattern.
  // The pattern fills at least half of the lower triangle (every variable of the arm's
  // problems shares a block with every other): a dense Cholesky factors it several times
  // faster than the simplicial sparse one, so the sparse path is skipped.
  bool dense_pattern_ = false;
  mutable Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower> sparse_llt_;
  mutable Eigen::LLT<Eigen::MatrixXd> dense_llt_;
  mutable Eigen::LDLT<Eigen::MatrixXd> dense_ldlt_;
  mutable Eigen::MatrixXd packed_;  // Scratch: the svec(V_kj) of one block, column by column.
};

}  // namespace hinfmc::synthesis
