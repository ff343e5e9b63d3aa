// The feasibility certificate of a candidate point: the eigenvalues of every LMI block,
// computed from the same LmiProblem the solver used, independently of the solver's own
// (Cholesky-based) feasibility test. A solver's KKT point is not a certificate by itself;
// gains are only used when this says feasible.
//
// Thread safety: certify() is a pure function.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hinfmc/synthesis/lmi.hpp"

namespace hinfmc::synthesis {

struct BlockCertificate {
  std::string name;
  bool strict = true;
  Eigen::VectorXd eigenvalues;  ///< Ascending eigenvalues of F_k(x).
  double max_eigenvalue = 0.0;  ///< λmax(F_k(x)); the block holds when < 0 (strict) or <= 0.
  double margin = 0.0;          ///< −λmax(F_k(x)): how far inside the block is.
  bool holds = false;
};

struct Certificate {
  bool feasible = false;  ///< Every block holds and P ≻ 0.
  std::vector<BlockCertificate> blocks;
  /// λmin(P) when the problem has a symmetric variable named "P", NaN otherwise.
  double min_eigenvalue_P = 0.0;
  /// The margin the solver was asked for (strict blocks as F ⪯ −required_margin·I).
  double required_margin = 0.0;
  /// Every strict block satisfies F_k(x) ⪯ −required_margin·I up to 1e-9 relative rounding.
  bool meets_required_margin = false;
  /// Names and values of the failing blocks, empty when feasible.
  std::string failures;
};

/// Eigenvalue check of every block of `lmi` at x (strict blocks: λmax < 0, non-strict:
/// λmax <= 0) and of P (λmin > 0). An x of the wrong size yields feasible = false.
Certificate certify(const LmiProblem& lmi, const Eigen::VectorXd& x, double required_margin);

}  // namespace hinfmc::synthesis
