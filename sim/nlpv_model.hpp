#pragma once
// The NLPV model of DESIGN.md §1 (paper eq. 1, 23):
//   ẋ = A(ρ)x + Bu + Φ(x),  A(ρ) = (1 − ρ)A₁ + ρA₂,  Φ(x) = a·sin(x) elementwise,
// shared by the nlpv plant (with its trial's true vertices plus ΔA and ω) and by the
// estimators (always with the nominal vertices). Fixed-size 4-state algebra; inputs and
// outputs have run-time size bounded at compile time, so nothing allocates per step.
#include <Eigen/Core>

namespace hinfmc::sim {

constexpr int kStates = 4;
constexpr int kMaxInputs = 4;
constexpr int kMaxOutputs = 4;

using State = Eigen::Matrix<double, kStates, 1>;
using Input = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxInputs, 1>;
using Output = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxOutputs, 1>;
using InputMatrix = Eigen::Matrix<double, kStates, Eigen::Dynamic, 0, kStates, kMaxInputs>;
using OutputMatrix = Eigen::Matrix<double, Eigen::Dynamic, kStates, 0, kMaxOutputs, kStates>;
using GainMatrix = Eigen::Matrix<double, kStates, Eigen::Dynamic, 0, kStates, kMaxOutputs>;
using StateMatrix = Eigen::Matrix<double, kStates, kStates>;

/// ẋ = A(ρ)x + Bu + a·sin(x) with two polytope vertices.
struct NlpvModel {
  StateMatrix A1 = StateMatrix::Zero();
  StateMatrix A2 = StateMatrix::Zero();
  InputMatrix B = InputMatrix::Identity(kStates, kStates);
  double phi_gain = 0.5;  ///< a in Φ(x) = a·sin(x); the paper's 0.5

  StateMatrix A(double rho) const { return (1.0 - rho) * A1 + rho * A2; }
  State phi(const State& x) const { return phi_gain * x.array().sin().matrix(); }
  /// ∂Φ/∂x = a·diag(cos x).
  StateMatrix phi_jacobian(const State& x) const {
    return (phi_gain * x.array().cos()).matrix().asDiagonal();
  }
  State derivative(const State& x, double rho, const Input& u) const {
    return A(rho) * x + B * u + phi(x);
  }
};

}  // namespace hinfmc::sim
