#include "hinfmc/synthesis/lmi.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "hinfmc/synthesis/log_det_barrier.hpp"
#include "tests/support/instances.hpp"

namespace hinfmc::synthesis {
namespace {

TEST(AffineMatrix, BlockEvaluatesToTheMatrixItDescribes) {
  std::mt19937_64 generator(11);
  const Eigen::MatrixXd A = testing::uniform_matrix(3, 3, generator);
  const Eigen::MatrixXd C = testing::uniform_matrix(2, 3, generator);
  LmiProblem lmi;
  const AffineMatrix P = lmi.AddSymmetric("P", 3);
  const AffineMatrix Y = lmi.AddFull("Y", 3, 2);
  const AffineMatrix mu = lmi.AddScalar("mu");
  lmi.AddBlock("block",
               block_matrix({{A.transpose() * P + P * A + Y * C + C.transpose() * Y.transpose(), Y},
                             {Y.transpose(), -mu.TimesIdentity(2)}}),
               true);

  Eigen::MatrixXd Pv = testing::uniform_matrix(3, 3, generator);
  Pv = (Pv + Pv.transpose()).eval();
  const Eigen::MatrixXd Yv = testing::uniform_matrix(3, 2, generator);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(lmi.num_variables());
  lmi.Assign("P", Pv, x);
  lmi.Assign("Y", Yv, x);
  lmi.Assign("mu", Eigen::MatrixXd::Constant(1, 1, 0.7), x);

  Eigen::MatrixXd expected(5, 5);
  expected << A.transpose() * Pv + Pv * A + Yv * C + C.transpose() * Yv.transpose(), Yv,
      Yv.transpose(), -0.7 * Eigen::MatrixXd::Identity(2, 2);
  EXPECT_LT((lmi.blocks()[0].Evaluate(x) - expected).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((lmi.Value("P", x) - Pv).cwiseAbs().maxCoeff(), 0.0 + 1e-15);
  EXPECT_LT((lmi.Value("Y", x) - Yv).cwiseAbs().maxCoeff(), 0.0 + 1e-15);
  EXPECT_EQ(lmi.num_variables(), 6 + 6 + 1);
}

TEST(AffineMatrix, AsymmetricBlockIsRejectedWithItsName) {
  LmiProblem lmi;
  const AffineMatrix Y = lmi.AddFull("Y", 2, 2);
  try {
    lmi.AddBlock("not_symmetric", Y, true);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not_symmetric"), std::string::npos);
  }
}

// The arm's angles-only LMI with the disk, and a barrier on it with a margin of −1e3: that
// shifts every strict block by +1e3 I, so points near the hint are inside the domain.
LmiProblem arm_angles_lmi() {
  SynthesisProblem problem;
  problem.A = testing::arm_vertices();
  problem.C = testing::output_matrix(4, false);
  problem.L_f = 0.3;
  problem.disk = DiskRegion{};
  return build_lmi(problem);
}
constexpr double kShiftingMargin = -1e3;

Eigen::VectorXd point_near_hint(const LmiProblem& lmi, std::mt19937_64& generator) {
  return lmi.initial_point() + 0.3 * testing::uniform_matrix(lmi.num_variables(), 1, generator);
}

// x + h e_j.
Eigen::VectorXd moved(Eigen::VectorXd x, int j, double h) {
  x(j) += h;
  return x;
}

TEST(LogDetBarrier, GradientAndHessianMatchFiniteDifferences) {
  const LmiProblem lmi = arm_angles_lmi();
  LogDetBarrier barrier(lmi, kShiftingMargin);
  std::mt19937_64 generator(3);
  const Eigen::VectorXd x = point_near_hint(lmi, generator);
  const double tau = 0.7;
  ASSERT_TRUE(barrier.SetPoint(x));
  const Eigen::VectorXd g = barrier.Gradient(tau);
  const Eigen::MatrixXd H = barrier.Hessian(tau);
  const double h = 1e-5;
  for (int j = 0; j < x.size(); ++j) {
    ASSERT_TRUE(barrier.SetPoint(moved(x, j, h)));
    const double f_plus = barrier.Value(tau);
    const Eigen::VectorXd g_plus = barrier.Gradient(tau);
    ASSERT_TRUE(barrier.SetPoint(moved(x, j, -h)));
    const double f_minus = barrier.Value(tau);
    const Eigen::VectorXd g_minus = barrier.Gradient(tau);
    EXPECT_NEAR((f_plus - f_minus) / (2 * h), g(j), 1e-7 * std::max(1.0, std::abs(g(j))));
    EXPECT_LT(((g_plus - g_minus) / (2 * h) - H.col(j)).cwiseAbs().maxCoeff(),
              1e-7 * std::max(1.0, H.cwiseAbs().maxCoeff()));
  }
  EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-14 * H.cwiseAbs().maxCoeff());
}

// D³B[u, u, e_j] is the derivative of uᵀ∇²B(x)u along e_j: central differences of the
// (already checked) Hessian.
TEST(LogDetBarrier, ThirdDerivativeMatchesFiniteDifferencesOfTheHessian) {
  const LmiProblem lmi = arm_angles_lmi();
  LogDetBarrier barrier(lmi, kShiftingMargin);
  std::mt19937_64 generator(5);
  const Eigen::VectorXd x = point_near_hint(lmi, generator);
  const Eigen::VectorXd u = testing::uniform_matrix(lmi.num_variables(), 1, generator);
  ASSERT_TRUE(barrier.SetPoint(x));
  const Eigen::VectorXd T = barrier.ThirdDerivative(u);
  const double h = 1e-5;
  for (int j = 0; j < x.size(); ++j) {
    ASSERT_TRUE(barrier.SetPoint(moved(x, j, h)));
    const double q_plus = u.dot(barrier.Hessian(1.0) * u);
    ASSERT_TRUE(barrier.SetPoint(moved(x, j, -h)));
    const double q_minus = u.dot(barrier.Hessian(1.0) * u);
    EXPECT_NEAR((q_plus - q_minus) / (2 * h), T(j), 1e-6 * std::max(1.0, T.cwiseAbs().maxCoeff()))
        << "variable " << j;
  }
}

// The central point x(τ), by damped Newton steps on φ_τ from x until the Newton decrement is
// below 1e-12 (the test fails if that takes more than 100 steps).
Eigen::VectorXd central_point(const LmiProblem& lmi, Eigen::VectorXd x, double tau) {
  LogDetBarrier barrier(lmi, kShiftingMargin);
  for (int step = 0; step < 100; ++step) {
    EXPECT_TRUE(barrier.SetPoint(x));
    if (barrier.NewtonDecrement(tau) < 1e-12) return x;
    Eigen::VectorXd newton = barrier.Gradient(tau);
    EXPECT_TRUE(barrier.SolveHessian(tau, newton));
    const double value = barrier.Value(tau);
    double alpha = 1.0;
    while (!barrier.SetPoint(x - alpha * newton) || barrier.Value(tau) > value) alpha /= 2.0;
    x -= alpha * newton;
  }
  ADD_FAILURE() << "no central point at tau = " << tau;
  return x;
}

// x' and x'' of the central path against central differences of central points computed
// independently (Newton to a decrement of 1e-12) at τ(1 − ε), τ, τ(1 + ε). τ = 2, not 1, so
// that a misplaced factor τ shows. (Differences are O(ε²) ≈ 1e-6 relative; measured 2e-7 and
// 5e-7.)
TEST(LogDetBarrier, CentralPathDerivativesMatchFiniteDifferencesOfCentralPoints) {
  const LmiProblem lmi = arm_angles_lmi();
  LogDetBarrier barrier(lmi, kShiftingMargin);
  std::mt19937_64 generator(7);
  const double tau = 2.0;
  const Eigen::VectorXd x = central_point(lmi, point_near_hint(lmi, generator), tau);
  const double eps = 1e-3;
  const Eigen::VectorXd x_plus = central_point(lmi, x, tau * (1 + eps));
  const Eigen::VectorXd x_minus = central_point(lmi, x, tau * (1 - eps));
  const Eigen::VectorXd velocity_fd = (x_plus - x_minus) / (2 * eps * tau);
  const Eigen::VectorXd acceleration_fd = (x_plus - 2 * x + x_minus) / (eps * eps * tau * tau);

  ASSERT_TRUE(barrier.SetPoint(x));
  Eigen::VectorXd velocity;
  Eigen::VectorXd acceleration;
  ASSERT_TRUE(barrier.CentralPathDerivatives(tau, velocity, acceleration));
  EXPECT_LT((velocity - velocity_fd).norm(), 1e-5 * velocity.norm());
  EXPECT_LT((acceleration - acceleration_fd).norm(), 1e-4 * acceleration.norm());
}

}  // namespace
}  // namespace hinfmc::synthesis
