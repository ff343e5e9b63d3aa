// The estimators' predictions (sim/prediction.hpp) against independent computations: the nlpv
// plant's own RK4 step, central finite differences of the maps, the closed-form polynomials
// of RK4 on a linear model, Eigen's matrix exponential of the Van Loan block, and a fine
// quadrature of the held-input integral.
#include "hinfmc/sim/prediction.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <unsupported/Eigen/MatrixFunctions>

#include "hinfmc/sim/plants.hpp"
#include "tests/support/batch_agreement.hpp"

namespace hinfmc::sim {
namespace {

using testing::test_model;

constexpr double kH = 0.01;
const State kX(0.3, -1.2, 2.0, 0.1);
const IntervalSchedule kRho(0.2, 0.35, 0.5);  // ρ moving over the interval

double worst(const StateMatrix& a, const StateMatrix& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

/// The nlpv plant's RK4 step from x with ω held, on the nominal model itself (no ΔA), ρ at
/// the stage times t, t + h/2, t + h as `kRho` gives them.
State plant_step(const NlpvModel& model, const State& x, const Input& u, const State& omega) {
  NlpvPlant plant(
      model, ModelUncertainty{},
      [](double t) { return t < kH / 4       ? kRho.start
                            : t < 3 * kH / 4 ? kRho.middle
                                             : kRho.end; },
      kH);
  plant.reset(x, 0.0);
  return plant.step(u, omega);
}

TEST(Prediction, Rk4IsThePlantsOwnStepOnTheNominalModel) {
  for (InputModel input : {InputModel::Paper, InputModel::Torque}) {
    const NlpvModel model = test_model(input);
    const Input u = Input::Constant(4, 0.8);
    const State expected = plant_step(model, kX, u, State::Zero());
    EXPECT_LT((predict(model, Prediction::Rk4, kH, kRho, kX, u) - expected).cwiseAbs().maxCoeff(),
              1e-15);
    EXPECT_LT((linearize_prediction(model, Prediction::Rk4, kH, kRho, kX, u).x - expected)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15);
  }
}

TEST(Prediction, EachJacobianMatchesACentralDifferenceOfItsMap) {
  // ∂x⁺/∂x by central differences of predict(); ∂x⁺/∂ω of the rk4 prediction by central
  // differences of the plant's step in ω (the prediction has no ω: the plant is the
  // independent map). Step 1e-6: truncation ~1e-12, rounding ~1e-10.
  const double e = 1e-6;
  for (InputModel input : {InputModel::Paper, InputModel::Torque})
    for (Prediction prediction : {Prediction::Euler, Prediction::Rk4, Prediction::Exact}) {
      const NlpvModel model = test_model(input);
      const Input u = Input::Constant(4, 0.8);
      const LinearizedPrediction map = linearize_prediction(model, prediction, kH, kRho, kX, u);
      StateMatrix numeric;
      for (int j = 0; j < kStates; ++j) {
        State plus = kX, minus = kX;
        plus[j] += e;
        minus[j] -= e;
        numeric.col(j) = (predict(model, prediction, kH, kRho, plus, u) -
                          predict(model, prediction, kH, kRho, minus, u)) /
                         (2 * e);
      }
      const double transition_error = worst(map.transition, numeric);
      std::printf("prediction %d, input %d: |dx+/dx - central difference| = %.2e\n",
                  static_cast<int>(prediction), static_cast<int>(input), transition_error);
      EXPECT_LT(transition_error, 1e-7);
      if (prediction == Prediction::Rk4) {
        StateMatrix noise;
        for (int j = 0; j < kStates; ++j) {
          State plus = State::Zero(), minus = State::Zero();
          plus[j] = e;
          minus[j] = -e;
          noise.col(j) =
              (plant_step(model, kX, u, plus) - plant_step(model, kX, u, minus)) / (2 * e);
        }
        EXPECT_LT(worst(map.noise_input, noise), 1e-7);
      }
    }
}

TEST(Prediction, TheDeviationFormIsTheDifferenceOfTwoPredictions) {
  // For a large δ the subtraction loses nothing and is the independent value; for the UKF's
  // tiny offsets the deviation form keeps its relative accuracy where the subtraction loses
  // about as many digits as |x|/|δ| has (checked against the linearization, to O(|δ|²)).
  for (InputModel input : {InputModel::Paper, InputModel::Torque})
    for (Prediction prediction : {Prediction::Euler, Prediction::Rk4, Prediction::Exact}) {
      const NlpvModel model = test_model(input);
      const Input u = Input::Constant(4, 0.8);
      const State large(0.1, -0.2, 0.05, 0.3);
      const State direct = predict(model, prediction, kH, kRho, kX + large, u) -
                           predict(model, prediction, kH, kRho, kX, u);
      EXPECT_LT((predict_deviation(model, prediction, kH, kRho, kX, large, u) - direct)
                    .cwiseAbs()
                    .maxCoeff(),
                1e-15);
      const State tiny = 1e-9 * large;
      const State linear =
          linearize_prediction(model, prediction, kH, kRho, kX, u).transition * tiny;
      EXPECT_LT((predict_deviation(model, prediction, kH, kRho, kX, tiny, u) - linear)
                    .cwiseAbs()
                    .maxCoeff(),
                1e-9 * 1e-9 * 10);  // the O(|δ|²) term: |δ|² × |∂²x⁺/∂x²| ≲ 10
    }
}

TEST(Prediction, Rk4OnALinearModelIsTheDegreeFourPolynomialOfHA) {
  // Φ(x) = 0, constant ρ: Φ = Σ_{j≤4}(hA)ʲ/j!, Γ = h Σ_{j≤3}(hA)ʲ/(j+1)! S (DESIGN.md §12).
  for (InputModel input : {InputModel::Paper, InputModel::Torque}) {
    NlpvModel model = test_model(input);
    model.phi_gain = 0;
    const double rho = 0.4;
    const StateMatrix hA = kH * model.A(rho);
    StateMatrix Phi = StateMatrix::Identity(), Gamma = StateMatrix::Zero(),
                power = StateMatrix::Identity();
    double factorial = 1;
    for (int j = 1; j <= 4; ++j) {
      Gamma += kH * power / (factorial * j);  // h (hA)^(j-1) / j!
      power = power * hA;
      factorial *= j;
      Phi += power / factorial;
    }
    const StateMatrix S = driven_rows(input, State::Ones()).asDiagonal();
    const LinearizedPrediction map =
        linearize_prediction(model, Prediction::Rk4, kH, rho, kX, Input::Zero(4));
    EXPECT_LT(worst(map.transition, Phi), 1e-14);
    EXPECT_LT(worst(map.noise_input, Gamma * S), 1e-16);
    EXPECT_LT((map.x - Phi * kX).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(Prediction, HeldInputDiscretizationIsTheVanLoanBlockExponential) {
  // Against Eigen's matrix exponential (Padé, scaling and squaring) of the 8 × 8 block
  // h [[A, I], [0, 0]], for a step that needs no squaring and ones that need several.
  const NlpvModel model = test_model();
  for (double h : {0.001, 0.01, 0.1, 1.0}) {
    const StateMatrix A = model.A(0.3);
    Eigen::Matrix<double, 8, 8> block = Eigen::Matrix<double, 8, 8>::Zero();
    block.topLeftCorner<4, 4>() = h * A;
    block.topRightCorner<4, 4>() = h * StateMatrix::Identity();
    const Eigen::Matrix<double, 8, 8> exponential = block.exp();
    const HeldInputDiscretization d = discretize_held_input(A, h);
    const double scale = exponential.cwiseAbs().maxCoeff();
    std::printf("h = %g: %d squarings, |Phi - expm| = %.2e, |Gamma - expm| = %.2e (max %.3g)\n", h,
                held_input_squarings((h * A).cwiseAbs().colwise().sum().maxCoeff()),
                worst(d.Phi, exponential.topLeftCorner<4, 4>()),
                worst(d.Gamma, exponential.topRightCorner<4, 4>()), scale);
    EXPECT_LT(worst(d.Phi, exponential.topLeftCorner<4, 4>()), 1e-13 * scale);
    EXPECT_LT(worst(d.Gamma, exponential.topRightCorner<4, 4>()), 1e-13 * scale);
  }
}

TEST(Prediction, HeldInputDiscretizationMatchesAFineQuadratureOfItsIntegrals) {
  // Φ = e^{hA} solves Ẋ = AX, X(0) = I at s = h; Γ = ∫₀ʰ X(s) ds. X is integrated here by
  // 2000 RK4 substeps and Γ by composite Simpson on the same nodes (errors ~1e-15).
  const NlpvModel model = test_model();
  const StateMatrix A = model.A(0.7);
  const int n = 2000;  // even
  const double ds = kH / n;
  StateMatrix X = StateMatrix::Identity(), Gamma = StateMatrix::Identity();  // weight 1 at s = 0
  for (int i = 1; i <= n; ++i) {
    const StateMatrix k1 = A * X, k2 = A * (X + ds / 2 * k1), k3 = A * (X + ds / 2 * k2),
                      k4 = A * (X + ds * k3);
    X += ds / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    Gamma += (i == n ? 1.0 : i % 2 == 1 ? 4.0 : 2.0) * X;
  }
  Gamma *= ds / 3;
  const HeldInputDiscretization d = discretize_held_input(A, kH);
  std::printf("|Phi - quadrature| = %.2e, |Gamma - quadrature| = %.2e\n", worst(d.Phi, X),
              worst(d.Gamma, Gamma));
  EXPECT_LT(worst(d.Phi, X), 1e-10);
  EXPECT_LT(worst(d.Gamma, Gamma), 1e-10);
}

TEST(Prediction, EulerIsTheFormTheDiskLmiCertifies) {
  const NlpvModel model = test_model(InputModel::Torque);
  const Input u = Input::Constant(4, 0.8);
  const LinearizedPrediction map = linearize_prediction(model, Prediction::Euler, kH, kRho, kX, u);
  EXPECT_EQ(map.x, State(kX + kH * model.derivative(kX, kRho.start, u)));
  EXPECT_EQ(map.transition, StateMatrix(StateMatrix::Identity() +
                                        kH * (model.A(kRho.start) + model.phi_jacobian(kX))));
  EXPECT_EQ(map.noise_input, StateMatrix(kH * StateMatrix(State(0, 1, 0, 1).asDiagonal())));
}

}  // namespace
}  // namespace hinfmc::sim
