// Estimators and plants against hand-written formulas and analytic solutions.
#include "hinfmc/sim/estimators.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <unsupported/Eigen/MatrixFunctions>

#include "hinfmc/sim/arm.hpp"
#include "hinfmc/sim/plants.hpp"

namespace hinfmc::sim {
namespace {

NlpvModel test_model() {
  NlpvModel m;
  m.A1 << 0, 1, 0, 0, -25, -0.7, 27, 0.9, 0, 0, 0, 1, 34, 1.8, -100, -3;
  m.A2 << 0, 1, 0, 0, -22, -0.4, 0, 0.4, 0, 0, 0, 1, 46, 0.9, 0, -1.5;
  m.B = InputMatrix::Identity(4, 4);
  m.phi_gain = 0.5;
  return m;
}

TEST(EkfPaper, UsesThePrintedJacobianAndOmitsBu) {
  const NlpvModel model = test_model();
  PaperExtendedKalmanFilter ekf(model, OutputMatrix::Identity(4, 4), 0.01);
  const State x_hat(0.3, -1.2, 2.0, 0.1);
  const double rho = 0.37;
  const Eigen::Matrix4d printed = (1 - rho) * model.A1 + rho * model.A2 +
                                  Eigen::Vector4d(0.1 * std::cos(0.3), 0.1 * std::cos(-1.2),
                                                  0.1 * std::cos(2.0), 0.1 * std::cos(0.1))
                                      .asDiagonal()
                                      .toDenseMatrix();
  EXPECT_LT((ekf.jacobian(x_hat, rho) - printed).cwiseAbs().maxCoeff(), 1e-15);
  // Eq. (31): x̂ + Δt(A(ρ)x̂ + Φ(x̂)), no Bu even though u ≠ 0.
  const Eigen::Vector4d phi(0.5 * std::sin(0.3), 0.5 * std::sin(-1.2), 0.5 * std::sin(2.0),
                            0.5 * std::sin(0.1));
  const Eigen::Vector4d expected =
      x_hat + 0.01 * (((1 - rho) * model.A1 + rho * model.A2) * x_hat + phi);
  EXPECT_LT((ekf.predict(x_hat, rho) - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(EkfDiscrete, ItsTransitionIsTheJacobianOfTheEulerMapWithBu) {
  const NlpvModel model = test_model();
  const double dt = 0.01;
  DiscreteExtendedKalmanFilter ekf(model, OutputMatrix::Identity(4, 4), dt);
  const State x_hat(0.3, -1.2, 2.0, 0.1);
  const Input u = Input::Constant(4, 0.8);
  // Central-difference Jacobian of the Euler map x + Δt f(x, ρ, u).
  auto euler = [&](const State& x) { return State(x + dt * model.derivative(x, 0.6, u)); };
  Eigen::Matrix4d numeric;
  for (int j = 0; j < 4; ++j) {
    State plus = x_hat, minus = x_hat;
    plus[j] += 1e-6;
    minus[j] -= 1e-6;
    numeric.col(j) = (euler(plus) - euler(minus)) / 2e-6;
  }
  EXPECT_LT((ekf.transition(x_hat, 0.6) - numeric).cwiseAbs().maxCoeff(), 1e-8);
  // With no measurement information (r huge) the step is the Euler prediction, Bu included.
  DiscreteFilterOptions blind;
  blind.noise.r = 1e30;
  DiscreteExtendedKalmanFilter predictor(model, OutputMatrix::Identity(4, 4), dt, blind);
  predictor.reset(x_hat, Output::Zero(4));
  predictor.step(0.6, u, Output::Zero(4));
  EXPECT_LT((predictor.estimate() - euler(x_hat)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Ekf, OneStepMatchesTheTextbookFormulasWithDenseInverse) {
  const NlpvModel model = test_model();
  const double dt = 0.01, q = 0.005, r = 0.005;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(2, 4);
  C(0, 0) = 1;
  C(1, 2) = 1;
  PaperExtendedKalmanFilter ekf(model, C, dt);
  const State x0(1, 1, 1, 1);
  const Output y(Eigen::Vector2d(0.1, -0.2));
  ekf.reset(x0, y);
  ekf.step(0.5, Input::Constant(4, 1.0), y);

  const Eigen::MatrixXd A = 0.5 * model.A1 + 0.5 * model.A2;
  const Eigen::MatrixXd F = A + Eigen::MatrixXd((0.1 * x0.array().cos()).matrix().asDiagonal());
  const Eigen::VectorXd x_pred = x0 + dt * (A * x0 + 0.5 * Eigen::VectorXd(x0.array().sin()));
  const Eigen::MatrixXd P0 = Eigen::MatrixXd::Identity(4, 4);
  const Eigen::MatrixXd P_pred = P0 + dt * (F * P0 + P0 * F.transpose() + q * P0);
  const Eigen::MatrixXd K =
      P_pred * C.transpose() *
      (C * P_pred * C.transpose() + r * Eigen::MatrixXd::Identity(2, 2)).inverse();
  const Eigen::VectorXd x_new = x_pred + K * (Eigen::Vector2d(0.1, -0.2) - C * x_pred);
  const Eigen::MatrixXd P_new = (Eigen::MatrixXd::Identity(4, 4) - K * C) * P_pred;
  EXPECT_LT((ekf.estimate() - x_new).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((ekf.covariance() - 0.5 * (P_new + P_new.transpose())).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(Ekf, ClipsTheEstimateAndBoundsTheCovariance) {
  NlpvModel model = test_model();
  PaperEkfOptions options;
  options.p_max = 2.0;
  options.p0 = 50.0;  // starts far above the bound
  PaperExtendedKalmanFilter ekf(model, OutputMatrix::Identity(4, 4), 0.01, options);
  const Output far(Eigen::Vector4d(100, -100, 100, -100));
  ekf.reset(State(3.1, 0, 0, 0), far);
  for (int k = 0; k < 50; ++k) ekf.step(0.5, Input::Zero(4), far);
  EXPECT_LE(ekf.estimate().cwiseAbs().maxCoeff(), 3.14159265358979323846);
  EXPECT_LE(ekf.covariance().diagonal().maxCoeff(), 2.0 + 1e-12);
  EXPECT_GE(
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(ekf.covariance()).eigenvalues().minCoeff(),
      -1e-12);
}

TEST(HinfObserver, StepIsAnEulerPredictionCorrectedWithTheNewMeasurement) {
  const NlpvModel model = test_model();
  GainMatrix L1 = GainMatrix::Identity(4, 4) * 20, L2 = GainMatrix::Identity(4, 4) * 40;
  L2(1, 0) = 5;
  HinfObserver observer(model, OutputMatrix::Identity(4, 4), L1, L2, 0.01);
  const State x_hat(0.5, 0.1, -0.3, 0.2);
  observer.reset(x_hat, Output(Eigen::Vector4d::Constant(9.0)));  // y₀ is not used
  const Output y(Eigen::Vector4d(0.4, 0.0, -0.1, 0.3));
  const Input u = Input::Constant(4, 0.7);
  observer.step(0.25, u, y);
  const Eigen::Matrix4d L = 0.75 * L1 + 0.25 * L2;
  const Eigen::Vector4d predicted = x_hat + 0.01 * model.derivative(x_hat, 0.25, u);
  const Eigen::Vector4d expected = predicted + 0.01 * L * (Eigen::Vector4d(y) - predicted);
  EXPECT_LT((observer.estimate() - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(NlpvPlant, ConvergesToTheMatrixExponentialAtTheIntegratorsOrder) {
  NlpvModel model = test_model();
  model.phi_gain = 0;
  const State x0(0.2, 0, -0.1, 0.3);
  const Eigen::Vector4d exact = (model.A(0.3) * 1.0).exp() * x0;
  auto error = [&](PlantIntegrator integrator, double dt) {
    NlpvPlant plant(
        model, ModelUncertainty{}, [](double) { return 0.3; }, dt, integrator);
    plant.reset(x0, 0);
    State x = x0;
    const int steps = static_cast<int>(std::lround(1.0 / dt));
    for (int k = 0; k < steps; ++k) x = plant.step(Input::Zero(4), State::Zero());
    EXPECT_NEAR(plant.time(), 1.0, 1e-12);
    return (x - exact).cwiseAbs().maxCoeff();
  };
  // Halving Δt divides the global error by 2^order: 16 for RK4, 2 for Euler.
  const double rk4 = error(PlantIntegrator::RungeKutta4, 0.01);
  EXPECT_LT(rk4, 1e-5);
  EXPECT_NEAR(rk4 / error(PlantIntegrator::RungeKutta4, 0.005), 16.0, 2.0);
  const double euler = error(PlantIntegrator::Euler, 0.001);
  EXPECT_NEAR(euler / error(PlantIntegrator::Euler, 0.0005), 2.0, 0.2);
}

TEST(NlpvPlant, ConstantNoiseAndDeltaAEnterTheDerivative) {
  NlpvModel model = test_model();
  ModelUncertainty delta;
  delta.delta_A = Eigen::Matrix4d::Identity() * 0.05;
  NlpvPlant plant(
      model, delta, [](double) { return 0.5; }, 0.01, PlantIntegrator::Euler);
  const State x0(0.2, 0.1, -0.1, 0.3);
  plant.reset(x0, 0);
  const State omega(0.01, -0.02, 0.03, 0.0);
  const Input u = Input::Constant(4, 0.4);
  const State x1 = plant.step(u, omega);
  const State expected = x0 + 0.01 * (model.derivative(x0, 0.5, u) + 0.05 * x0 + omega);
  EXPECT_LT((x1 - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ModelUncertainty, TimeVaryingStaysWithinTheBound) {
  ModelUncertainty delta;
  delta.delta_A.setRandom();
  delta.time_varying = true;
  delta.frequency = 3;
  delta.phase = 0.4;
  const double bound = Eigen::JacobiSVD<Eigen::Matrix4d>(delta.delta_A).singularValues()[0];
  for (double t = 0; t < 5; t += 0.01)
    EXPECT_LE(Eigen::JacobiSVD<Eigen::Matrix4d>(delta.at(t)).singularValues()[0], bound + 1e-12);
}

TEST(MultibodyPlant, NoNoiseNoDeltaAMatchesTheNominalSimbodySimulationExactly) {
  Arm plant_arm, bare_arm;
  InputMatrix B = InputMatrix::Identity(4, 4);
  MultibodyPlant plant(plant_arm, B, ModelUncertainty{}, 0.01);
  const State x0 = State::Zero();
  plant.reset(x0, 0);
  bare_arm.start(x0, SimulationOptions{});
  State x = x0;
  for (int k = 0; k < 300; ++k) {
    const double t = 0.01 * k;
    const Input u = Input::Constant(4, std::sin(2 * t));
    // The documented mapping τ = M(q)·S(Bu), by the arm's M·v operator (the plant's way)
    // and, to rounding, by its explicit mass matrix.
    const Vector2d q(x[0], x[2]), a(u[1], u[3]);
    const Vector2d tau = bare_arm.mass_times(q, a);
    ASSERT_LT((tau - bare_arm.mass_matrix(q) * a).norm(), 1e-13);
    const Vector4d bare = bare_arm.advance(tau, 0.01);
    const State& stepped = plant.step(u, State::Zero());
    ASSERT_EQ(0, std::memcmp(bare.data(), stepped.data(), sizeof(Vector4d))) << "step " << k;
    EXPECT_EQ(plant.last_torque(), tau);
    x = stepped;
  }
  EXPECT_GT(x.cwiseAbs().maxCoeff(), 1e-2);  // it moved
}

}  // namespace
}  // namespace hinfmc::sim
