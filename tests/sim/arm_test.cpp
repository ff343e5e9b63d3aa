// The Simbody arm against physics and against an independent closed-form model.
#include "hinfmc/sim/arm.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "hinfmc/sim/arm_closed_form.hpp"

namespace hinfmc::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

ArmParameters frictionless() {
  ArmParameters p;
  p.friction = {0, 0};
  return p;
}

std::vector<Vector4d> sample_states(int count, unsigned seed) {
  // Deterministic, library-independent sampling: a 64-bit LCG mapped to [-1, 1).
  std::uint64_t s = seed;
  auto uniform = [&s] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  std::vector<Vector4d> states;
  for (int i = 0; i < count; ++i)
    states.emplace_back(kPi * uniform(), 3 * uniform(), kPi * uniform(), 3 * uniform());
  return states;
}

TEST(Arm, MatchesClosedFormModelAtArbitraryStates) {
  ArmParameters p;
  p.payload = 0.8;
  Arm arm(p);
  const ClosedFormArm closed(p);
  for (const Vector4d& x : sample_states(50, 7)) {
    const Vector2d q(x[0], x[2]);
    const Vector2d tau(0.3 * x[1], -0.7 * x[3]);
    EXPECT_LT((arm.mass_matrix(q) - closed.mass_matrix(q)).norm(), 1e-12);
    EXPECT_LT((arm.bias_forces(x) - closed.bias_forces(x)).norm(), 1e-11);
    EXPECT_LT((arm.derivative(x, tau) - closed.derivative(x, tau)).norm(), 1e-10);
  }
}

TEST(Arm, EnergyIsConservedWithoutFrictionOrTorque) {
  // Both routes: Simbody's RK-Merson at 1e-8 and the operator RK4 at one step per sample.
  for (const Integrator integrator : {Integrator::RungeKuttaMerson, Integrator::RungeKutta4}) {
    SCOPED_TRACE(to_string(integrator));
    Arm arm(frictionless());
    SimulationOptions options;
    options.integrator = integrator;
    options.accuracy = 1e-8;
    const Vector4d x0(1.0, 0.0, -0.5, 0.5);
    const double e0 = arm.energy(x0);
    arm.start(x0, options);
    double worst = 0;
    Vector4d x = x0;
    for (int k = 0; k < 1000; ++k) {
      x = arm.advance(Vector2d::Zero(), 0.01);
      worst = std::max(worst, std::abs(arm.energy(x) - e0));
    }
    EXPECT_NEAR(arm.time(), 10.0, 1e-9);
    // The arm swings for real (not a trivially resting state)...
    EXPECT_GT((x - x0).norm(), 0.1);
    // ...and energy drifts by no more than the integrator's accuracy scale allows.
    EXPECT_LT(worst / std::abs(e0), 1e-5) << "energy drift " << worst << " J of " << e0 << " J";
  }
}

TEST(Arm, EnergyDecreasesMonotonicallyWithFriction) {
  Arm arm;  // nominal friction, no torque
  SimulationOptions options;
  options.integrator = Integrator::RungeKuttaMerson;
  options.accuracy = 1e-8;
  const Vector4d x0(1.0, 0.0, -0.5, 0.5);
  arm.start(x0, options);
  double previous = arm.energy(x0);
  const double first = previous;
  for (int k = 0; k < 1000; ++k) {
    const double e = arm.energy(arm.advance(Vector2d::Zero(), 0.01));
    ASSERT_LE(e, previous + 1e-9) << "energy rose at step " << k;
    previous = e;
  }
  EXPECT_LT(previous, first - 0.1 * std::abs(first));
}

TEST(Arm, LinearizationMatchesCentralDifferencesAndClosedForm) {
  Arm arm;
  const ClosedFormArm closed(arm.parameters());
  for (const Vector2d& q : {Vector2d(0, 0), Vector2d(kPi / 4, kPi / 4), Vector2d(-0.7, 1.9)}) {
    const Linearization lin = arm.linearize(q);
    // f vanishes at the operating point under τ*.
    EXPECT_LT(arm.derivative(Vector4d(q[0], 0, q[1], 0), lin.tau).norm(), 1e-10);
    // Plain two-point central differences with a different step, computed here.
    const double h = 1e-6;
    Matrix4d A_cd;
    Matrix42d B_cd;
    const Vector4d x_star(q[0], 0, q[1], 0);
    for (int j = 0; j < 4; ++j) {
      Vector4d plus = x_star, minus = x_star;
      plus[j] += h;
      minus[j] -= h;
      A_cd.col(j) = (arm.derivative(plus, lin.tau) - arm.derivative(minus, lin.tau)) / (2 * h);
    }
    for (int j = 0; j < 2; ++j) {
      Vector2d plus = lin.tau, minus = lin.tau;
      plus[j] += h;
      minus[j] -= h;
      B_cd.col(j) = (arm.derivative(x_star, plus) - arm.derivative(x_star, minus)) / (2 * h);
    }
    EXPECT_LT((lin.A - A_cd).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((lin.B - B_cd).cwiseAbs().maxCoeff(), 1e-6);
    const Linearization exact = closed.linearize_at_rest(q);
    EXPECT_LT((lin.A - exact.A).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((lin.B - exact.B).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((lin.tau - exact.tau).norm(), 1e-12);
  }
}

TEST(Arm, HangingRestLinearizationHasKinematicStructure) {
  Arm arm;
  const Linearization lin = arm.linearize(Vector2d::Zero());
  const Eigen::RowVector4d row0(0, 1, 0, 0), row2(0, 0, 0, 1);
  EXPECT_LT((lin.A.row(0) - row0).norm(), 1e-9);
  EXPECT_LT((lin.A.row(2) - row2).norm(), 1e-9);
  EXPECT_LT(lin.B.row(0).norm(), 1e-9);
  EXPECT_LT(lin.B.row(2).norm(), 1e-9);
  EXPECT_LT(lin.tau.norm(), 1e-12);
  // Hanging is a stable rest point: gravity stiffens, friction damps.
  const Eigen::Vector4cd eigenvalues = lin.A.eigenvalues();
  for (int i = 0; i < 4; ++i) EXPECT_LT(eigenvalues[i].real(), 0);
}

TEST(Arm, PayloadChangesMassMatrixAndGravityTorqueAsPhysicsSays) {
  ArmParameters light;
  light.payload = 0.0;
  ArmParameters heavy = light;
  heavy.payload = 1.7;
  Arm arm(light);
  const Vector2d horizontal(kPi / 2, 0);
  const Vector2d tau_light = arm.gravity_compensating_torque(horizontal);
  const Matrix2d M_light = arm.mass_matrix(Vector2d(0.3, 0.9));
  arm.set_payload(heavy.payload);
  const Vector2d tau_heavy = arm.gravity_compensating_torque(horizontal);
  const Matrix2d M_heavy = arm.mass_matrix(Vector2d(0.3, 0.9));

  const double g = light.gravity, l1 = light.link_length[0], l2 = light.link_length[1];
  const double mp = heavy.payload;
  EXPECT_NEAR(tau_heavy[0] - tau_light[0], mp * g * (l1 + l2), 1e-10);
  EXPECT_NEAR(tau_heavy[1] - tau_light[1], mp * g * l2, 1e-10);
  // A point mass at the tip adds mp·J(q)ᵀJ(q), J the tip Jacobian.
  const double c2 = std::cos(0.9);
  Matrix2d dM;
  dM << mp * (l1 * l1 + l2 * l2 + 2 * l1 * l2 * c2), mp * (l2 * l2 + l1 * l2 * c2),
      mp * (l2 * l2 + l1 * l2 * c2), mp * l2 * l2;
  EXPECT_LT((M_heavy - M_light - dM).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Arm, OtherParametersChangePerTrial) {
  Arm arm;
  ArmParameters longer = arm.parameters();
  longer.link_length[0] = 0.6;
  longer.link_mass[1] = 2.0;
  longer.friction = {0.5, 0.05};
  arm.set_parameters(longer);
  const ClosedFormArm closed(longer);
  for (const Vector4d& x : sample_states(10, 3))
    EXPECT_LT(
        (arm.derivative(x, Vector2d(0.1, 0.2)) - closed.derivative(x, Vector2d(0.1, 0.2))).norm(),
        1e-10);
}

TEST(Arm, OneArmPerThreadGivesIdenticalNumbersOnOneAndTwoThreads) {
  // The same batch of simulations + linearizations, once on 1 thread and once on 2, with
  // one Arm per thread as the contract says; results must agree bit for bit.
  const int jobs = 8;
  auto run = [&](int threads) {
    std::vector<Vector4d> finals(jobs);
    std::vector<Matrix4d> As(jobs);
#pragma omp parallel num_threads(threads)
    {
      Arm arm;
#pragma omp for schedule(dynamic, 1)
      for (int j = 0; j < jobs; ++j) {
        arm.set_payload(0.1 * j);
        As[j] = arm.linearize(Vector2d(0.1 * j, -0.05 * j)).A;
        arm.start(Vector4d(0.2 * j, 0, -0.1 * j, 0), SimulationOptions{});
        Vector4d x;
        for (int k = 0; k < 200; ++k) x = arm.advance(Vector2d(std::sin(0.02 * k), 0.1), 0.01);
        finals[j] = x;
      }
    }
    return std::make_pair(finals, As);
  };
  const auto one = run(1);
  const auto two = run(2);
  for (int j = 0; j < jobs; ++j) {
    EXPECT_EQ(0, std::memcmp(one.first[j].data(), two.first[j].data(), sizeof(Vector4d)));
    EXPECT_EQ(0, std::memcmp(one.second[j].data(), two.second[j].data(), sizeof(Matrix4d)));
  }
}

TEST(Arm, ZeroOrderHoldTorqueIsApplied) {
  // Holding the gravity-compensating torque keeps the arm at rest at a raised point;
  // zero torque lets it fall.
  Arm arm;
  const Vector2d q(kPi / 3, 0.2);
  const Vector2d tau = arm.gravity_compensating_torque(q);
  SimulationOptions accurate;
  accurate.integrator = Integrator::RungeKuttaMerson;
  accurate.accuracy = 1e-9;  // the raised rest point is unstable: errors grow like e^{5t}
  arm.start(Vector4d(q[0], 0, q[1], 0), accurate);
  Vector4d x;
  for (int k = 0; k < 100; ++k) x = arm.advance(tau, 0.01);
  EXPECT_LT((x - Vector4d(q[0], 0, q[1], 0)).norm(), 1e-6);
  arm.start(Vector4d(q[0], 0, q[1], 0), SimulationOptions{});
  for (int k = 0; k < 10; ++k) x = arm.advance(Vector2d::Zero(), 0.01);
  EXPECT_GT((x - Vector4d(q[0], 0, q[1], 0)).norm(), 1e-2);
}

TEST(Arm, OperatorAccelerationsEqualTheRealizedDerivative) {
  // The rk4 route's q̈ (kinematics, residual force, M⁻¹) against realize(Acceleration) with
  // Simbody's own gravity and damper forces, after payload and link changes too (the cached
  // link weights must follow the parameters).
  Arm arm;
  for (const double payload : {0.0, 0.5, 1.7}) {
    ArmParameters p;
    p.payload = payload;
    p.link_length[0] = 0.45 + 0.1 * payload;
    p.friction = {0.3, 0.05 + payload};
    p.gravity = 9.0 + payload;
    arm.set_parameters(p);
    for (const Vector4d& x : sample_states(40, 11)) {
      const Vector2d tau(0.4 * x[1] - 1, 0.9 * x[2]);
      const Vector4d reference = arm.derivative(x, tau);
      const Vector2d qdd = arm.accelerations(x, tau);
      EXPECT_LT((qdd - Vector2d(reference[1], reference[3])).norm(), 1e-12 * (1 + reference.norm()))
          << "payload " << payload << " at " << x.transpose();
      const Vector2d a(x[1], -x[3]);
      EXPECT_LT(
          (arm.mass_times(Vector2d(x[0], x[2]), a) - arm.mass_matrix(Vector2d(x[0], x[2])) * a)
              .norm(),
          1e-13);
    }
  }
}

/// The arm driven by a torque that changes every sample, from x0, for n samples.
std::vector<Vector4d> driven_trajectory(Arm& arm, const SimulationOptions& options, int n) {
  const Vector4d x0(0.3, -0.5, 0.8, 1.0);
  arm.start(x0, options);
  std::vector<Vector4d> path;
  for (int k = 0; k < n; ++k)
    path.push_back(arm.advance(Vector2d(3 * std::sin(0.07 * k), -std::cos(0.11 * k)), 0.01));
  return path;
}

double worst_difference(const std::vector<Vector4d>& a, const std::vector<Vector4d>& b) {
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, (a[k] - b[k]).norm());
  return worst;
}

TEST(Arm, OperatorRk4IsFourthOrderAndAgreesWithTightRkMerson) {
  Arm arm;
  SimulationOptions reference;
  reference.integrator = Integrator::RungeKuttaMerson;
  reference.accuracy = 1e-11;
  const std::vector<Vector4d> tight = driven_trajectory(arm, reference, 300);
  SimulationOptions rk4;
  rk4.integrator = Integrator::RungeKutta4;
  double previous = 0;
  for (const int steps : {1, 2, 4}) {
    rk4.steps_per_sample = steps;
    const double error = worst_difference(driven_trajectory(arm, rk4, 300), tight);
    EXPECT_EQ(arm.realizations(), 300LL * steps * 4) << "4 q̈ per step, nothing else";
    EXPECT_LT(error, 1e-4 / (steps * steps * steps * steps));
    // Halving h divides the error by ~16 (until the reference's own error shows).
    if (steps > 1) {
      EXPECT_NEAR(previous / error, 16, 5) << steps << " steps per sample";
    }
    previous = error;
  }
  EXPECT_NEAR(arm.time(), 3.0, 1e-12);
}

TEST(Arm, OperatorRk4EqualsRk4OnTheClosedFormModel) {
  // A second, independent implementation: the same RK4 on ClosedFormArm's f(x, τ).
  ArmParameters p;
  p.payload = 0.9;
  Arm arm(p);
  const ClosedFormArm closed(p);
  SimulationOptions rk4;
  rk4.integrator = Integrator::RungeKutta4;
  const std::vector<Vector4d> simbody = driven_trajectory(arm, rk4, 300);
  Vector4d x(0.3, -0.5, 0.8, 1.0);
  const double h = 0.01;
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const Vector2d tau(3 * std::sin(0.07 * k), -std::cos(0.11 * k));
    const Vector4d k1 = closed.derivative(x, tau);
    const Vector4d k2 = closed.derivative(x + h / 2 * k1, tau);
    const Vector4d k3 = closed.derivative(x + h / 2 * k2, tau);
    const Vector4d k4 = closed.derivative(x + h * k3, tau);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    worst = std::max(worst, (simbody[k] - x).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Arm, Rk4RefusesZeroStepsPerSample) {
  Arm arm;
  SimulationOptions rk4;
  rk4.steps_per_sample = 0;
  EXPECT_THROW(arm.start(Vector4d::Zero(), rk4), std::invalid_argument);
}

TEST(ArmParameters, RejectsImpossibleValuesNamingTheField) {
  ArmParameters p;
  p.link_mass[1] = -1;
  try {
    p.validate();
    FAIL() << "negative mass accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("arm.link_mass[1]"), std::string::npos) << e.what();
  }
  p = ArmParameters{};
  p.payload = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = ArmParameters{};
  p.com[0] = 0.9;  // beyond the 0.5 m link
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace hinfmc::sim
