// Observer synthesis end to end: build the LMIs, solve them with Ipopt, certify the solution,
// and recover the vertex gains L_i = −P⁻¹Y_i.
//
// Algorithm of synthesize():
//   1. validate the problem (InvalidProblem with the reason when malformed);
//   2. the paper formulation without the disk and without both P ⪰ I and κ is not solved:
//        - when κ is absent and C has full column rank, unboundedness is proven constructively:
//          with P = R = I and Y_i = −(σ_i/2)(CᵀC)⁻¹Cᵀ (so Y_iC = −(σ_i/2)I) the block's Schur
//          complement is A_iᵀ + A_i − σ_iI + Q + (L_φ² + L_f² + 2α)I + I + I/γ, which is ≺ 0
//          for σ_i large enough, for every γ > 0; such points are built for
//          γ = 10⁻¹, …, 10⁻⁴ and each is certified by the eigenvalue check (certificate.hpp).
//          The result is Unbounded, the points are the evidence (γ → 0 while ‖L_i‖ ~ 1/γ → ∞);
//        - otherwise (rank-deficient C, or κ without P ⪰ I) unboundedness is not proven and the
//          problem is refused as InvalidProblem with the reason;
//   3. solve_lmi(), then certify() at the returned point;
//   4. gamma = objective (paper) or √objective (bounded-real); gains only when certified.
//
// Thread safety: synthesize() may be called from any thread; the Ipopt part is serialized by
// the solver's process-wide mutex (ipopt_lmi_solver.hpp).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinfmc/synthesis/certificate.hpp"
#include "hinfmc/synthesis/formulations.hpp"
#include "hinfmc/synthesis/ipopt_lmi_solver.hpp"
#include "hinfmc/synthesis/lmi.hpp"

namespace hinfmc::synthesis {

/// Certified feasible points of the unnormalized paper LMI with γ → 0 (the unboundedness proof).
struct UnboundednessEvidence {
  std::vector<double> gamma;           ///< γ of each point.
  std::vector<double> max_gain_norm;   ///< max_i ‖L_i‖₂ at each point.
  std::vector<double> max_eigenvalue;  ///< Largest eigenvalue over the LMI blocks at each point.
};

class SynthesisResult {
 public:
  SynthesisProblem problem;  ///< Echo of the input.
  LmiProblem lmi;            ///< The LMIs that were solved (also what write_sdpa exports).
  ObjectiveKind objective = ObjectiveKind::GammaSquared;
  double objective_value = 0.0;    ///< mu (bounded-real) or gamma (paper); NaN without solution.
  double gamma = 0.0;              ///< H∞ level; NaN unless solved.
  Eigen::MatrixXd P;               ///< Lyapunov matrix at the returned point (empty without one).
  std::vector<Eigen::MatrixXd> Y;  ///< Y_i at the returned point (empty without one).
  double epsilon = 0.0;            ///< S-procedure multiplier (bounded-real), NaN otherwise.
  Eigen::MatrixXd R;               ///< Uncertainty multiplier (paper), empty otherwise.
  Certificate certificate;
  SolverSummary solver;
  std::optional<UnboundednessEvidence> unboundedness;
  std::vector<std::string> notes;  ///< Observations a designer should read (active bounds, ...).

  /// Solved to optimality and every LMI block certified by its eigenvalues.
  bool certified() const { return solver.status == SolverStatus::Optimal && certificate.feasible; }
  /// The vertex gains L_i = −P⁻¹Y_i. Throws std::logic_error (with the solver's reason) unless
  /// certified().
  const std::vector<Eigen::MatrixXd>& gains() const;

 private:
  friend SynthesisResult synthesize(const SynthesisProblem&, const SolverOptions&);
  std::vector<Eigen::MatrixXd> L_;
};

/// Synthesizes the polytopic observer (see the algorithm above). Never throws for bad input:
/// malformed problems come back with solver.status == InvalidProblem and the reason.
SynthesisResult synthesize(const SynthesisProblem& problem, const SolverOptions& options = {});

}  // namespace hinfmc::synthesis
