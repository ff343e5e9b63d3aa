#include "synthesis/log_det_barrier.hpp"

#include <cmath>

namespace hinfmc::synthesis {

LogDetBarrier::LogDetBarrier(const LmiProblem& lmi, double margin)
    : lmi_(lmi), margin_(margin), c_(lmi.objective()) {
  for (const LmiBlock& block : lmi.blocks()) degree_ += block.size;
  R_.resize(lmi.blocks().size());
}

bool LogDetBarrier::SetPoint(const Eigen::VectorXd& x) {
  x_ = x;
  log_det_ = 0.0;
  for (size_t k = 0; k < lmi_.blocks().size(); ++k) {
    const LmiBlock& block = lmi_.blocks()[k];
    Eigen::MatrixXd G = -block.Evaluate(x);
    if (block.strict) G.diagonal().array() -= margin_;
    Eigen::LLT<Eigen::MatrixXd> llt(G);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::MatrixXd L = llt.matrixL();
    const Eigen::VectorXd d = L.diagonal();
    if ((d.array() <= 0.0).any() || !d.allFinite()) return false;
    log_det_ += 2.0 * d.array().log().sum();
    R_[k] =
        L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(block.size, block.size));
  }
  return std::isfinite(log_det_);
}

double LogDetBarrier::Value(double tau) const {
  return c_.dot(x_) - tau * log_det_;
}

Eigen::VectorXd LogDetBarrier::Gradient(double tau) const {
  Eigen::VectorXd g = c_;
  for (size_t k = 0; k < lmi_.blocks().size(); ++k) {
    const Eigen::MatrixXd W = R_[k].transpose() * R_[k];
    for (const LmiTerm& term : lmi_.blocks()[k].terms) {
      double trace = 0.0;  // tr(W F_kj) from the upper-triangle entries of F_kj.
      for (const SymmetricEntry& e : term.entries) {
        trace += (e.row == e.col ? 1.0 : 2.0) * e.value * W(e.row, e.col);
      }
      g(term.variable) += tau * trace;
    }
  }
  return g;
}

Eigen::MatrixXd LogDetBarrier::Hessian(double tau) const {
  const int n = lmi_.num_variables();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (size_t k = 0; k < lmi_.blocks().size(); ++k) {
    const LmiBlock& block = lmi_.blocks()[k];
    const int m = block.size;
    const Eigen::MatrixXd& R = R_[k];
    // Column t of V is svec(R F_kj Rᵀ) for the t-th term: the lower triangle column by column,
    // off-diagonal entries times √2, so that svec(A)ᵀsvec(B) = ⟨A, B⟩_F. R is lower
    // triangular, so column i of R is zero above row i.
    const int packed = m * (m + 1) / 2;
    Eigen::MatrixXd V =
        Eigen::MatrixXd::Zero(packed, static_cast<Eigen::Index>(block.terms.size()));
    for (size_t t = 0; t < block.terms.size(); ++t) {
      double* v = V.col(static_cast<Eigen::Index>(t)).data();
      for (const SymmetricEntry& e : block.terms[t].entries) {
        // F has e.value at (i, l) and (l, i): R F Rᵀ gains value·(r_i r_lᵀ + r_l r_iᵀ).
        const int i = e.row;
        const int l = e.col;
        const double* ri = R.col(i).data();
        const double* rl = R.col(l).data();
        const double w = i == l ? e.value : 2.0 * e.value;  // Diagonal: value·r_i r_iᵀ.
        for (int b = 0, offset = 0; b < m; offset += m - b, ++b) {
          // Entries (a, b), a >= b, of the symmetric update; nonzero only for b >= i (or l).
          const double rib = ri[b];
          const double rlb = rl[b];
          if (rib == 0.0 && rlb == 0.0) continue;
          for (int a = b; a < m; ++a) {
            const double update = i == l ? w * ri[a] * rib : 0.5 * w * (ri[a] * rlb + rl[a] * rib);
            v[offset + a - b] += a == b ? update : M_SQRT2 * update;
          }
        }
      }
    }
    Eigen::MatrixXd gram(V.cols(), V.cols());
    gram.setZero();
    gram.selfadjointView<Eigen::Lower>().rankUpdate(V.transpose());
    for (Eigen::Index a = 0; a < V.cols(); ++a) {
      const int i = block.terms[static_cast<size_t>(a)].variable;
      for (Eigen::Index b = 0; b <= a; ++b) {
        const int j = block.terms[static_cast<size_t>(b)].variable;
        H(i, j) += tau * gram(a, b);
        if (i != j) H(j, i) += tau * gram(a, b);
      }
    }
  }
  return H;
}

}  // namespace hinfmc::synthesis
