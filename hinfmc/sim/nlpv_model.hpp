#pragma once
// The NLPV model of DESIGN.md §1 (paper eq. 1, 23):
//   ẋ = A(ρ)x + Bu + Φ(x),  A(ρ) = (1 − ρ)A₁ + ρA₂,  Φ(x) = a·sin(x) elementwise,
// with one of two input models (DESIGN.md §11 "Physics"):
//   paper   Bu and Φ act on every row, as printed (then x₂ ≠ dx₁/dt);
//   torque  Bu, Φ (and the plant's ΔA·x and ω) act on the acceleration rows 2 and 4 only,
//           as joint torques do on a rigid arm (the multibody plant): with vertices whose
//           kinematic rows are [0 1 0 0], [0 0 0 1], x₂ = dx₁/dt and x₄ = dx₃/dt hold.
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

enum class InputModel { Paper, Torque };

/// v restricted to the rows `input` drives: every row (paper), rows 2 and 4 (torque).
inline State driven_rows(InputModel input, State v) {
  if (input == InputModel::Torque) v[0] = v[2] = 0;
  return v;
}
/// B with the rows `input` does not drive set to zero.
inline InputMatrix driven_input_rows(InputModel input, InputMatrix B) {
  if (input == InputModel::Torque) B.row(0).setZero(), B.row(2).setZero();
  return B;
}

/// ẋ = A(ρ)x + Bu + Φ(x) with two polytope vertices; Φ_j(x) = a_j sin(x_j), a_j = a on the
/// rows the input model drives and 0 elsewhere. B is used as given: build it with
/// driven_input_rows(input, B) (TrialSetup::nominal_model() does).
struct NlpvModel {
  StateMatrix A1 = StateMatrix::Zero();
  StateMatrix A2 = StateMatrix::Zero();
  InputMatrix B = InputMatrix::Identity(kStates, kStates);
  double phi_gain = 0.5;  ///< a in Φ(x) = a·sin(x); the paper's 0.5
  InputModel input = InputModel::Paper;

  StateMatrix A(double rho) const { return (1.0 - rho) * A1 + rho * A2; }
  /// (a_1, …, a_4): a on the driven rows, 0 elsewhere.
  State phi_weights() const { return driven_rows(input, State(State::Constant(phi_gain))); }
  State phi(const State& x) const { return phi_weights().cwiseProduct(x.array().sin().matrix()); }
  /// ∂Φ/∂x = diag(a_j cos x_j).
  StateMatrix phi_jacobian(const State& x) const {
    return phi_weights().cwiseProduct(x.array().cos().matrix()).asDiagonal();
  }
  State derivative(const State& x, double rho, const Input& u) const {
    return A(rho) * x + B * u + phi(x);
  }
};

}  // namespace hinfmc::sim
