// JSON form of synthesis results (the `hinfmc synth --json` output). Matrices are row-major
// nested arrays; non-finite numbers (no solution) become null.
//
// Keys of to_json(const SynthesisResult&):
//   formulation ("bounded-real" | "paper"), objective ("gamma" | "gamma^2"), objective_value,
//   gamma, C, Q, G (or null), L_f, L_phi, dt (disk time step or null), disk ({q, r} or null),
//   alpha, normalization {P_at_least_identity, kappa}, vertices[] {A, rho (unit vector of the
//   vertex in the simplex)}, P, Y[], L[] (empty unless certified), epsilon, R, certified,
//   certificate {feasible, max_eigenvalues[], margins[], blocks[], min_eigenvalue_P,
//   required_margin, meets_required_margin, failures}, solver {status, reason, iterations,
//   phase1_iterations, centerings, seconds, objective, gap_bound, dual_residual},
//   unboundedness ({gamma[], max_gain_norm[], max_eigenvalue[]} or null), notes[].
//
// Thread safety: pure functions.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "hinfmc/synthesis/certificate.hpp"
#include "hinfmc/synthesis/ipopt_lmi_solver.hpp"
#include "hinfmc/synthesis/synthesize.hpp"

namespace hinfmc::synthesis {

/// A matrix as row-major nested arrays ([[a00, a01], [a10, a11]]).
nlohmann::json matrix_to_json(const Eigen::MatrixXd& M);
nlohmann::json to_json(const Certificate& certificate);
nlohmann::json to_json(const SolverSummary& summary);
nlohmann::json to_json(const SynthesisResult& result);

}  // namespace hinfmc::synthesis
