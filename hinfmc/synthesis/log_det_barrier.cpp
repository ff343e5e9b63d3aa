#include "hinfmc/synthesis/log_det_barrier.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace hinfmc::synthesis {
namespace {

// Offset of column b in the packed lower triangle (column by column) of an m×m matrix.
inline int packed_column(int m, int b) {
  return b * m - b * (b - 1) / 2;
}

}  // namespace

LogDetBarrier::LogDetBarrier(const LmiProblem& lmi, double margin)
    : lmi_(lmi), margin_(margin), c_(lmi.objective()) {
  const int n = lmi.num_variables();
  for (const LmiBlock& block : lmi.blocks()) degree_ += block.size;
  R_.resize(lmi.blocks().size());

  // The pattern: rows of every column, from the pairs of terms of each block.
  std::vector<std::vector<int>> rows_of(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) rows_of[static_cast<size_t>(j)].push_back(j);
  for (const LmiBlock& block : lmi.blocks()) {
    for (size_t a = 0; a < block.terms.size(); ++a) {
      for (size_t b = 0; b < a; ++b) {  // Terms are sorted by variable: row > col.
        rows_of[static_cast<size_t>(block.terms[b].variable)].push_back(block.terms[a].variable);
      }
    }
  }
  std::vector<int> column_start(static_cast<size_t>(n) + 1, 0);
  for (int j = 0; j < n; ++j) {
    std::vector<int>& rows = rows_of[static_cast<size_t>(j)];
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    column_start[static_cast<size_t>(j) + 1] =
        column_start[static_cast<size_t>(j)] + static_cast<int>(rows.size());
    for (int i : rows) {
      hessian_rows_.push_back(i);
      hessian_cols_.push_back(j);
    }
  }
  auto slot = [&](int row, int col) {
    const std::vector<int>& rows = rows_of[static_cast<size_t>(col)];
    return column_start[static_cast<size_t>(col)] +
           static_cast<int>(std::lower_bound(rows.begin(), rows.end(), row) - rows.begin());
  };
  for (int j = 0; j < n; ++j) diagonal_slots_.push_back(slot(j, j));
  for (const LmiBlock& block : lmi.blocks()) {
    BlockSlots slots;
    for (size_t a = 0; a < block.terms.size(); ++a) {
      for (size_t b = 0; b <= a; ++b) {
        slots.slots.push_back(slot(block.terms[a].variable, block.terms[b].variable));
      }
    }
    block_slots_.push_back(std::move(slots));
  }
  hessian_.assign(hessian_rows_.size(), 0.0);

  // The sparse matrix of the scaled Hessian has exactly this pattern; its ordering and
  // elimination tree are computed once.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(hessian_rows_.size());
  for (size_t s = 0; s < hessian_rows_.size(); ++s) {
    triplets.emplace_back(hessian_rows_[s], hessian_cols_[s], 1.0);
  }
  scaled_.resize(n, n);
  scaled_.setFromTriplets(triplets.begin(), triplets.end());
  scaled_.makeCompressed();
  const double lower_entries = 0.5 * static_cast<double>(n) * (n + 1);
  dense_pattern_ = static_cast<double>(hessian_rows_.size()) >= 0.5 * lower_entries;
  if (n > 0 && !dense_pattern_) sparse_llt_.analyzePattern(scaled_);
}

bool LogDetBarrier::SetPoint(const Eigen::VectorXd& x) {
  if (loaded_ && x.size() == x_.size() && x == x_) return true;
  x_ = x;
  loaded_ = false;
  have_traces_ = false;
  have_hessian_ = false;
  have_factor_ = false;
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
  loaded_ = std::isfinite(log_det_);
  return loaded_;
}

double LogDetBarrier::Value(double tau) const {
  return c_.dot(x_) - tau * log_det_;
}

void LogDetBarrier::AddTraces(const std::vector<Eigen::MatrixXd>& M, double weight,
                              Eigen::VectorXd& out) const {
  for (size_t k = 0; k < lmi_.blocks().size(); ++k) {
    for (const LmiTerm& term : lmi_.blocks()[k].terms) {
      double trace = 0.0;  // tr(M_k F_kj) from the upper-triangle entries of F_kj.
      for (const SymmetricEntry& e : term.entries) {
        trace += (e.row == e.col ? 1.0 : 2.0) * e.value * M[k](e.row, e.col);
      }
      out(term.variable) += weight * trace;
    }
  }
}

void LogDetBarrier::ComputeTraces() const {
  if (have_traces_) return;
  std::vector<Eigen::MatrixXd> W(R_.size());
  for (size_t k = 0; k < R_.size(); ++k) W[k] = R_[k].transpose() * R_[k];
  traces_ = Eigen::VectorXd::Zero(c_.size());
  AddTraces(W, 1.0, traces_);
  have_traces_ = true;
}

Eigen::VectorXd LogDetBarrier::ThirdDerivative(const Eigen::VectorXd& u) const {
  assert(loaded_);
  // With V = R F(u) Rᵀ: W F(u) W F(u) W = Rᵀ V² R.
  std::vector<Eigen::MatrixXd> M(R_.size());
  for (size_t k = 0; k < R_.size(); ++k) {
    const Eigen::MatrixXd& R = R_[k];
    const Eigen::MatrixXd V = R * lmi_.blocks()[k].EvaluateLinear(u) * R.transpose();
    M[k] = R.transpose() * (V * V) * R;
  }
  Eigen::VectorXd out = Eigen::VectorXd::Zero(c_.size());
  AddTraces(M, 2.0, out);
  return out;
}

Eigen::VectorXd LogDetBarrier::Gradient(double tau) const {
  ComputeTraces();
  return c_ + tau * traces_;
}

void LogDetBarrier::ComputeHessian() const {
  if (have_hessian_) return;
  std::fill(hessian_.begin(), hessian_.end(), 0.0);
  Eigen::MatrixXd gram;
  for (size_t k = 0; k < lmi_.blocks().size(); ++k) {
    const LmiBlock& block = lmi_.blocks()[k];
    const int m = block.size;
    const Eigen::MatrixXd& R = R_[k];
    // Column t of packed_ is svec(R F_kj Rᵀ) for the t-th term: the lower triangle column by
    // column, off-diagonal entries times √2 (applied at the end), so that svec(A)ᵀsvec(B) =
    // ⟨A, B⟩_F. Column i of R (= r_i) is zero above row i, so an entry at (i, l), i <= l,
    // touches columns b >= i only.
    const int packed = m * (m + 1) / 2;
    const auto terms = static_cast<Eigen::Index>(block.terms.size());
    packed_.setZero(packed, terms);
    for (Eigen::Index t = 0; t < terms; ++t) {
      double* v = packed_.col(t).data();
      for (const SymmetricEntry& e : block.terms[static_cast<size_t>(t)].entries) {
        const int i = e.row;
        const int l = e.col;
        const double* ri = R.col(i).data();
        if (i == l) {  // value·r_i r_iᵀ.
          for (int b = i; b < m; ++b) {
            const double s = e.value * ri[b];
            double* column = v + packed_column(m, b) - b;
            for (int a = b; a < m; ++a) column[a] += s * ri[a];
          }
        } else {  // value·(r_i r_lᵀ + r_l r_iᵀ); r_l is zero above row l > i.
          const double* rl = R.col(l).data();
          for (int b = i; b < l; ++b) {
            const double s = e.value * ri[b];
            double* column = v + packed_column(m, b) - b;
            for (int a = l; a < m; ++a) column[a] += s * rl[a];
          }
          for (int b = l; b < m; ++b) {
            const double si = e.value * ri[b];
            const double sl = e.value * rl[b];
            double* column = v + packed_column(m, b) - b;
            for (int a = b; a < m; ++a) column[a] += sl * ri[a] + si * rl[a];
          }
        }
      }
    }
    for (int b = 0; b < m; ++b) {
      const int start = packed_column(m, b);
      packed_.middleRows(start + 1, m - b - 1) *= M_SQRT2;
    }
    gram.setZero(terms, terms);
    gram.selfadjointView<Eigen::Lower>().rankUpdate(packed_.transpose());
    const std::vector<int>& slots = block_slots_[k].slots;
    size_t index = 0;
    for (Eigen::Index a = 0; a < terms; ++a) {
      for (Eigen::Index b = 0; b <= a; ++b, ++index)
        hessian_[static_cast<size_t>(slots[index])] += gram(a, b);
    }
  }
  have_hessian_ = true;
}

const std::vector<double>& LogDetBarrier::BarrierHessianValues() const {
  ComputeHessian();
  return hessian_;
}

Eigen::MatrixXd LogDetBarrier::Hessian(double tau) const {
  ComputeHessian();
  const auto n = static_cast<Eigen::Index>(c_.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (size_t s = 0; s < hessian_.size(); ++s) {
    H(hessian_rows_[s], hessian_cols_[s]) = tau * hessian_[s];
    H(hessian_cols_[s], hessian_rows_[s]) = tau * hessian_[s];
  }
  return H;
}

// The barrier Hessian is ill-conditioned near the optimum (condition numbers ~1/τ²): symmetric
// Jacobi scaling D⁻¹ᐟ² H D⁻¹ᐟ² with D = diag(H), then sparse Cholesky (dense when the pattern
// is), falling back to a dense LLᵀ and then a dense pivoted LDLᵀ.
void LogDetBarrier::FactorHessian() const {
  if (have_factor_) return;
  ComputeHessian();
  have_factor_ = true;
  factor_ok_ = false;
  factor_dense_ = false;
  use_ldlt_ = false;
  const auto n = static_cast<Eigen::Index>(c_.size());
  jacobi_.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double d = hessian_[static_cast<size_t>(diagonal_slots_[static_cast<size_t>(j)])];
    if (!(d > 0.0) || !std::isfinite(d)) return;
    jacobi_(j) = 1.0 / std::sqrt(d);
  }
  double* values = scaled_.valuePtr();
  for (size_t s = 0; s < hessian_.size(); ++s) {
    values[s] = hessian_[s] * jacobi_(hessian_rows_[s]) * jacobi_(hessian_cols_[s]);
    if (!std::isfinite(values[s])) return;
  }
  if (!dense_pattern_) {
    sparse_llt_.factorize(scaled_);
    if (sparse_llt_.info() == Eigen::Success) {
      factor_ok_ = true;
      return;
    }
  }
  factor_dense_ = true;
  const Eigen::MatrixXd lower(scaled_);
  const Eigen::MatrixXd dense = lower.selfadjointView<Eigen::Lower>();
  dense_llt_.compute(dense);
  if (dense_llt_.info() == Eigen::Success) {
    factor_ok_ = true;
    return;
  }
  use_ldlt_ = true;
  dense_ldlt_.compute(dense);
  factor_ok_ = dense_ldlt_.info() == Eigen::Success && (dense_ldlt_.vectorD().array() > 0.0).all();
}

bool LogDetBarrier::SolveHessian(double tau, Eigen::VectorXd& v) const {
  FactorHessian();
  if (!factor_ok_) return false;
  const Eigen::VectorXd scaled = jacobi_.cwiseProduct(v);
  const Eigen::VectorXd solved = !factor_dense_ ? Eigen::VectorXd(sparse_llt_.solve(scaled))
                                 : use_ldlt_    ? Eigen::VectorXd(dense_ldlt_.solve(scaled))
                                                : Eigen::VectorXd(dense_llt_.solve(scaled));
  v = jacobi_.cwiseProduct(solved) / tau;
  return true;
}

bool LogDetBarrier::CentralPathDerivatives(double tau, Eigen::VectorXd& velocity,
                                           Eigen::VectorXd& acceleration) const {
  // SolveHessian applies (τ∇²B)⁻¹, so ∇²B⁻¹v = τ·SolveHessian(v).
  velocity = c_;
  if (!SolveHessian(tau, velocity)) return false;
  velocity /= tau;
  acceleration = ThirdDerivative(velocity);
  SolveHessian(tau, acceleration);  // The same factor: cannot fail now.
  acceleration = -2.0 * velocity / tau - tau * acceleration;
  return true;
}

double LogDetBarrier::NewtonDecrement(double tau) const {
  const Eigen::VectorXd g = Gradient(tau);
  Eigen::VectorXd step = g;
  if (!SolveHessian(tau, step)) return std::numeric_limits<double>::infinity();
  return std::sqrt(std::max(0.0, g.dot(step) / tau));
}

}  // namespace hinfmc::synthesis
