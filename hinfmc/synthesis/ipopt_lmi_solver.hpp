// Solving an LmiProblem with Ipopt: a log-det barrier path-following method whose centering
// steps are Ipopt solves (C++ TNLP interface, exact gradient and Hessian, MUMPS).
//
// Algorithm (DESIGN.md §2, "Solving LMIs with Ipopt"):
//
//   phase 1  find a strictly feasible x: minimize s over (x, s) subject to
//              F_k(x) − s·I ⪯ −m_k·I for every block k and cᵀx ≤ U,
//            starting from the problem's initial point with s = λmax + 1, along the same kind of
//            central path as phase 2; stop at the first point met with s < −10⁻³·s₀, or at a
//            central point with s < 0. A central point whose gap bound is below s proves (by its
//            barrier dual Z_k = τ G_k⁻¹) that no strictly feasible x with cᵀx ≤ U exists. U
//            starts at max(10, 10|cᵀx₀|) and grows by 10×, 100×, ... up to objective_bound while
//            the bound is what stops phase 1 (cᵀx > U/10 there); after that: Infeasible.
//   phase 2  from that x, follow the central path of φ_τ(x) = cᵀx − τ Σ_k log det G_k(x):
//              repeat: Ipopt minimizes φ_τ from x, stopped at the first iterate (after the
//                      start) whose Newton decrement is <= 0.4 (φ_τ is reported relative to the
//                      start so that its line search sees decreases far below |φ_τ|·10⁻¹⁶); stop
//                      when the gap bound τ(ν + (δ + √ν)δ/(1 − δ)) <= tolerance·max(|cᵀx|, 10⁻⁹) (ν
//                      = Σ size_k, δ the Newton decrement at x; Nesterov–Nemirovski); predictor: τ
//                      ← τ/β, x ← the second-order Taylor point of the central path,
//                      x + Δx' + ½Δ²x'' with Δ = −τ(1 − 1/β), x' = ∇²B⁻¹c/τ² and
//                      x'' = −2x'/τ − ∇²B⁻¹D³B[x', x'] (B the barrier), with the largest β tried
//                      (3× the last one, then down by 2×) whose point is strictly feasible and
//                      nearly central (Newton decrement <= 2); otherwise τ ← τ/2.
//            Both phases start with τ = max(1, |cᵀx|)/ν, except the very first path, which
//            starts at the τ whose Newton step from its (arbitrary) start point is shortest
//            (least ∇φ_τᵀ∇²φ_τ⁻¹∇φ_τ).
//            An objective below −1e12 or diverging Ipopt iterates mean Unbounded.
//
// Why not Benson–Vanderbei factor slacks (−F_k(x) − m I = S_k S_kᵀ)? Their Newton systems carry
// size_k(size_k + 1)/2 slack variables and as many equalities per block and fill in densely per
// block: for the 16-vertex, 8-state benchmark (blocks of size 28) that is ~2·10⁹ flops per
// iteration against ~10⁸ for the barrier Hessian above, and the factors become singular at the
// optimum, where LMI solutions live. The barrier Hessian is exactly the matrix an SDP
// interior-point method factors, so iterations cost about what CSDP's cost. Ipopt's barrier on
// diag(S_k) >= 0 equals −(μ/2) log det at feasibility, so both methods follow the same path.
//
// Every iterate is strictly feasible, so the returned x satisfies F_k(x) ≺ −m_k I exactly in
// floating point (verified afterwards by the certificate, see certificate.hpp).
//
// Thread safety: solve_lmi() may be called from any thread. Ipopt 3.11.9 with MUMPS is not
// reentrant (two concurrent solves abort the process), so every call holds one process-wide
// mutex for its whole duration: concurrent calls run one after another. Nothing is printed to
// stdout unless print_level > 0. Ipopt's own option file (./ipopt.opt) is never read.
#pragma once

#include <Eigen/Core>
#include <string>

#include "hinfmc/synthesis/lmi.hpp"

namespace hinfmc::synthesis {

struct SolverOptions {
  /// Relative optimality: stop when the duality-gap bound (see the algorithm) is at most
  /// tolerance·max(|cᵀx|, 10⁻⁹). Units: relative (dimensionless). The bound is conservative: the
  /// true gap is typically 10× smaller.
  double tolerance = 1e-7;
  /// When centering becomes numerically impossible before `tolerance` (the barrier Hessian's
  /// condition number grows like 1/τ²), the last central point is still returned as Optimal
  /// if its gap bound is at most acceptable_tolerance·max(|cᵀx|, 10⁻⁹) (the reason says so).
  double acceptable_tolerance = 1e-6;
  /// Strict blocks F_k(x) ≺ 0 are solved as F_k(x) ⪯ −margin·I. Units: those of the LMI entries.
  double margin = 1e-7;
  /// Limit on the total number of Ipopt (Newton) iterations over both phases.
  int max_iterations = 400;
  /// Limit on the wall time of one solve, seconds.
  double max_seconds = 300.0;
  /// 0: silent. 1: one line per centering on stdout. >= 2: also Ipopt's own output at
  /// Ipopt print_level = print_level + 1.
  int print_level = 0;
  /// β: the first reduction factor of the barrier weight τ (> 1); later ones adapt (see the
  /// algorithm).
  double barrier_reduction = 10.0;
  /// Largest objective bound U of phase 1 (see the algorithm): feasibility is only searched
  /// for with cᵀx <= objective_bound. Units: the objective's.
  double objective_bound = 1e9;
};

enum class SolverStatus {
  Optimal,         ///< Gap bound within tolerance at a strictly feasible point.
  Infeasible,      ///< No strictly feasible point (with the margin, and cᵀx <= objective_bound).
  Unbounded,       ///< The objective is unbounded below on the feasible set.
  IterationLimit,  ///< max_iterations reached before the tolerance.
  TimeLimit,       ///< max_seconds reached before the tolerance.
  NumericalFailure,  ///< Ipopt could not center (evaluation errors, tiny steps, ...).
  InvalidProblem,    ///< The input was rejected before solving; see reason.
};

/// "optimal", "infeasible", "unbounded", "iteration_limit", "time_limit", "numerical_failure",
/// "invalid_problem".
std::string to_string(SolverStatus status);

/// What happened during one solve (Ceres-style summary).
struct SolverSummary {
  SolverStatus status = SolverStatus::InvalidProblem;
  std::string reason;           ///< Why it stopped, in words, naming the quantities involved.
  int iterations = 0;           ///< Ipopt (Newton) iterations, both phases.
  int phase1_iterations = 0;    ///< Of which in phase 1.
  int centerings = 0;           ///< Ipopt solves (outer barrier iterations), both phases.
  double seconds = 0.0;         ///< Wall time of the whole solve.
  double objective = 0.0;       ///< cᵀx at the returned point (NaN when there is none).
  double gap_bound = 0.0;       ///< Duality-gap bound τ(ν + (δ + √ν)δ/(1 − δ)) at x.
  double dual_residual = 0.0;   ///< ‖∇φ_τ(x)‖∞ at the returned point (centering error).
  double barrier_weight = 0.0;  ///< Final τ.
  double phase1_shift = 0.0;    ///< s at the end of phase 1 (< 0: strictly feasible start).
  int num_variables = 0;
  int num_blocks = 0;
  int barrier_degree = 0;  ///< Σ size_k.

  /// One line: status, objective, iterations, time.
  std::string BriefReport() const;
  /// Several lines: everything above plus the reason.
  std::string FullReport() const;
};

/// The returned point x (strictly feasible whenever phase 1 succeeded; empty otherwise) and
/// the summary.
struct LmiSolution {
  Eigen::VectorXd x;
  SolverSummary summary;
};

/// Minimizes cᵀx subject to the blocks of `lmi` (see the algorithm above).
LmiSolution solve_lmi(const LmiProblem& lmi, const SolverOptions& options = {});

}  // namespace hinfmc::synthesis
