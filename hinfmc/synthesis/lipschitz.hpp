// Numerical Lipschitz constants for the synthesis inputs (paper §3.2, DESIGN.md §3). The
// functions are given as callbacks, so the study layer can plug in the Simbody arm; nothing
// here knows about the arm.
//
// Sampling is deterministic: either a full tensor grid (points_per_axis per coordinate,
// endpoints included) or `samples` points drawn uniformly from the box with SplitMix64 seeded
// by `seed` (u = (bits >> 11)·2⁻⁵³, x = lower + u·(upper − lower)), so results are identical
// on every platform and standard library.
//
// Thread safety: the estimators call the callbacks sequentially from the calling thread; they
// are safe to run concurrently when the callbacks are.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

namespace hinfmc::synthesis {

/// Axis-aligned box {x : lower <= x <= upper}.
struct BoxDomain {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
};

struct Sampling {
  enum class Scheme { Random, Grid };
  Scheme scheme = Scheme::Random;
  int samples = 1000;        ///< Random: number of points.
  int points_per_axis = 11;  ///< Grid: points per coordinate (>= 2); points_per_axisⁿ in all.
  std::uint64_t seed = 1;    ///< Random: SplitMix64 seed.
};

/// The sample points of `domain` under `sampling` (see the header comment).
std::vector<Eigen::VectorXd> sample_box(const BoxDomain& domain, const Sampling& sampling);

using VectorField = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
using MatrixField = std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>;

/// Eq. (26): max over sample pairs i < j of ‖Φ(x_i) − Φ(x_j)‖₂ / (‖x_i − x_j‖₂ + epsilon).
/// A lower bound of the true constant on the box (every ratio is); O(N²) pairs.
double lipschitz_pairwise(const VectorField& Phi, const BoxDomain& domain, const Sampling& sampling,
                          double epsilon = 1e-9);

/// max over samples of ‖∂Φ/∂x(x_i)‖₂ with the Jacobian from `jacobian` — on a convex domain
/// the sup of this norm is the Lipschitz constant itself.
double lipschitz_jacobian(const MatrixField& jacobian, const BoxDomain& domain,
                          const Sampling& sampling);

/// Same, with the Jacobian by central differences of Φ with step h·max(1, |x_j|) per coordinate.
double lipschitz_jacobian(const VectorField& Phi, const BoxDomain& domain, const Sampling& sampling,
                          double h = 1e-6);

/// Eq. (29) as printed: max over samples of ‖A(x_i) − A0‖_F / (‖x_i‖₂ + epsilon). Note that it
/// divides a matrix norm by a state norm, so it is not a bound on ‖ΔA‖ (its value changes with
/// the size of the domain even for a constant A(x)); kept to reproduce the paper's 0.09.
double uncertainty_bound_eq29(const MatrixField& A_of_x, const Eigen::MatrixXd& A0,
                              const BoxDomain& domain, const Sampling& sampling,
                              double epsilon = 1e-9);

/// The meaningful bound on ‖ΔA‖₂: max over parameter samples θ_i (e.g. payload masses) of
/// ‖A(θ_i) − A_nominal‖₂.
double uncertainty_bound_spectral(const MatrixField& A_of_parameter,
                                  const Eigen::MatrixXd& A_nominal, const BoxDomain& parameters,
                                  const Sampling& sampling);

}  // namespace hinfmc::synthesis
