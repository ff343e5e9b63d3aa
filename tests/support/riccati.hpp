// The Kalman filter's steady state as an independent oracle for the filter tests
// (tests/sim/kalman_filters_test.cpp) and the campaign's fair-comparison test
// (tests/model/fair_comparison_test.cpp). Header-only; Eigen is all it needs.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

namespace hinfmc::testing {

/// The stabilizing solution of the filter's a priori DARE
///   X = ΦXΦᵀ − ΦXCᵀ(CXCᵀ + R)⁻¹CXΦᵀ + Q
/// by the structure-preserving doubling algorithm (Chu, Fan, Lin & Wang 2004) applied to the
/// dual control DARE with A = Φᵀ, B = Cᵀ:
///   A₀ = A, G₀ = BR⁻¹Bᵀ, H₀ = Q;  W = (I + GₖHₖ)⁻¹
///   Aₖ₊₁ = AₖWAₖ,  Gₖ₊₁ = Gₖ + AₖWGₖAₖᵀ,  Hₖ₊₁ = Hₖ + AₖᵀHₖWAₖ  →  Hₖ → X quadratically,
/// stopped when |Hₖ₊₁ − Hₖ|_F <= 1e-16 |Hₖ₊₁|_F or after 200 doublings; Hₖ is symmetrized at
/// every step. No Kalman recursion is iterated, so it is independent of the filters under test.
/// Φ is n×n, C p×n, Q n×n symmetric PSD, R p×p symmetric PD (the discrete process and
/// measurement noise covariances); the caller checks the residual of the result.
/// Thread-safety: a pure function of its arguments.
inline Eigen::MatrixXd a_priori_dare(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& C,
                                     const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const Eigen::Index n = Phi.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd A = Phi.transpose();
  Eigen::MatrixXd G = C.transpose() * R.llt().solve(C);
  Eigen::MatrixXd H = Q;
  for (int k = 0; k < 200; ++k) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> W(I + G * H);
    const Eigen::MatrixXd WA = W.solve(A);
    const Eigen::MatrixXd H_next = H + A.transpose() * H * WA;
    G = G + A * W.solve(G) * A.transpose();
    A = A * WA;
    const double change = (H_next - H).norm();
    H = 0.5 * (H_next + H_next.transpose());
    if (change <= 1e-16 * H.norm()) break;
  }
  return H;
}

/// P = X − XCᵀ(CXCᵀ + R)⁻¹CX: the a posteriori covariance of the a priori X (the measurement
/// update of the Kalman filter; for X of a_priori_dare, the filter's steady-state P).
inline Eigen::MatrixXd a_posteriori(const Eigen::MatrixXd& X, const Eigen::MatrixXd& C,
                                    const Eigen::MatrixXd& R) {
  const Eigen::MatrixXd S = C * X * C.transpose() + R;
  return X - X * C.transpose() * S.llt().solve(C * X);
}

}  // namespace hinfmc::testing
