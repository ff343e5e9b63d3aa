// The observer-synthesis LMIs of DESIGN.md §2, built as one LmiProblem.
//
// Sign convention (paper eq. 20): Y_i = −P L_i, so L_i = −P⁻¹ Y_i and
// P(A_i − L_i C) = P A_i + Y_i C.
//
// (a) Formulation::Paper, eq. (21) as printed; variables P, R, Y_i, gamma; minimize gamma:
//       [ A_iᵀP + PA_i + CᵀY_iᵀ + Y_iC + Q + L_φ²R + L_f²P + 2αP    P     P  ]
//       [ P                                                      −R     0  ]  ≺ 0
//       [ P                                                       0   −γI  ]
//     optionally with the normalization P ⪰ I and the gain bound ‖Y_i‖₂ ≤ κ, i.e.
//     [[κI, Y_i], [Y_iᵀ, κI]] ⪰ 0 (both non-strict). Without the disk and without both of them
//     the problem is unbounded below in general (DESIGN §2a); see synthesize.hpp.
// (b) Formulation::BoundedReal (default); variables P, Y_i, epsilon, mu = γ²; minimize mu:
//       [ A_iᵀP + PA_i + CᵀY_iᵀ + Y_iC + εL_f²I + Q + 2αP    PG    P     wY_i ]
//       [ GᵀP                                              −εI    0     0    ]
//       [ P                                                 0   −μI     0    ]  ≺ 0
//       [ wY_iᵀ                                             0     0   −μI    ]
//     with G = I_n unless a structure Φ = Gφ is given (then −εI is k×k). With L_f = 0 (a
//     linear system) the GᵀP row and column and ε are left out: the block has no interior
//     otherwise. Q = I gives the
//     design reference's performance output z = e; L_φ does not enter (ΔA·x is part of the
//     exogenous disturbance). w (noise_weight, default 1) weighs the measurement noise v
//     against the disturbance w̃: γ bounds ‖e‖₂ / ‖(w̃, v/w)‖₂, so a larger w penalizes noise
//     amplification by the gains more.
// (c) Disk region |z + q| < r for the eigenvalues of A_i − L_iC, for either formulation:
//       [ −rP                qP + A_iᵀP + CᵀY_iᵀ ]
//       [ qP + PA_i + Y_iC   −rP                 ]  ≺ 0
// plus P ≻ 0 as its own strict block.
//
// Variable names in the LmiProblem: "P", "Y0", "Y1", ..., and "epsilon", "mu" (bounded-real)
// or "R", "gamma" (paper). Block names: "bounded_real[i]" or "paper[i]", "disk[i]",
// "P_positive", "P_normalization", "gain_bound[i]".
//
// Thread safety: pure functions on values.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hinfmc/synthesis/lmi.hpp"

namespace hinfmc::synthesis {

enum class Formulation { BoundedReal, Paper };

/// "bounded-real" or "paper".
std::string to_string(Formulation formulation);

/// What the LMI objective is: gamma itself (paper, linear −γI block) or gamma² (bounded-real).
enum class ObjectiveKind { Gamma, GammaSquared };

/// "gamma" or "gamma^2".
std::string to_string(ObjectiveKind kind);

ObjectiveKind objective_kind(Formulation formulation);

/// Chilali–Gahinet disk for Euler-stable gains with time step dt (DESIGN §2c): the eigenvalues
/// of A_i − L_iC lie in the disk of center −q and radius r, so those of I + dt(A_i − L_iC) lie
/// in the disk of center 1 − dt·q and radius dt·r (the unit disk for the defaults).
struct DiskRegion {
  double dt = 0.01;         ///< Observer time step, s.
  std::optional<double> r;  ///< Radius, 1/s; default 0.9/dt.
  std::optional<double> q;  ///< Center is −q, 1/s; default 1/dt.

  double radius() const { return r.value_or(0.9 / dt); }
  double center() const { return q.value_or(1.0 / dt); }
};

/// One observer-synthesis problem: polytope vertices, output matrix, Lipschitz data, choices.
struct SynthesisProblem {
  std::vector<Eigen::MatrixXd> A;  ///< Vertex matrices A_i, n×n, any number >= 1.
  Eigen::MatrixXd C;               ///< Output matrix, p×n.
  double L_f = 0.0;                ///< Lipschitz constant of Φ (or of φ when G is set).
  double L_phi = 0.0;              ///< Bound on ‖ΔA‖₂ (enters the paper formulation only).
  Eigen::MatrixXd Q;               ///< Performance weight, n×n; empty means identity.
  Formulation formulation = Formulation::BoundedReal;
  std::optional<DiskRegion> disk;    ///< Disk pole region; none by default.
  double alpha = 0.0;                ///< Guaranteed decay rate (adds 2αP), 1/s, >= 0.
  std::optional<Eigen::MatrixXd> G;  ///< Structure Φ = Gφ, n×k (bounded-real only).
  bool P_at_least_identity = false;  ///< Paper normalization P ⪰ I.
  std::optional<double> kappa;       ///< Paper gain bound ‖Y_i‖₂ <= kappa.
  double noise_weight = 1.0;         ///< w of the noise channel (bounded-real only), > 0.

  int n() const { return static_cast<int>(C.cols()); }
  int p() const { return static_cast<int>(C.rows()); }
  /// Q, or the n×n identity when Q is empty.
  Eigen::MatrixXd Q_or_identity() const;
};

/// Empty when the problem is well formed; otherwise what is wrong, naming the input.
std::string validate(const SynthesisProblem& problem);

/// The LMI problem of DESIGN §2 for `problem` (see the header comment). Throws
/// std::invalid_argument with validate()'s message when the problem is malformed.
LmiProblem build_lmi(const SynthesisProblem& problem);

}  // namespace hinfmc::synthesis
