#include "hinfmc/synthesis/lipschitz.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hinfmc::synthesis {
namespace {

Eigen::VectorXd half_sine(const Eigen::VectorXd& x) {
  return 0.5 * x.array().sin().matrix();
}

BoxDomain box(int n, double half_width) {
  return {Eigen::VectorXd::Constant(n, -half_width), Eigen::VectorXd::Constant(n, half_width)};
}

// Φ = 0.5 sin(x) elementwise has Lipschitz constant exactly 0.5 (slope at 0); every sampled
// estimate is a lower bound, so both must land in [0.495, 0.5].
TEST(Lipschitz, PairwiseEq26RecoversHalfSineOnAGrid) {
  Sampling grid;
  grid.scheme = Sampling::Scheme::Grid;
  grid.points_per_axis = 11;
  const VectorField Phi = half_sine;
  const double L = lipschitz_pairwise(Phi, box(4, 1.0), grid);
  EXPECT_LE(L, 0.5);
  EXPECT_GE(L, 0.495);
}

TEST(Lipschitz, JacobianNormRecoversHalfSineFromRandomSamples) {
  Sampling random;
  random.samples = 2000;
  random.seed = 42;
  const VectorField Phi = half_sine;
  const double L = lipschitz_jacobian(Phi, box(4, M_PI), random);
  EXPECT_LE(L, 0.5 + 1e-9);
  EXPECT_GE(L, 0.495);
  const MatrixField exact = [](const Eigen::VectorXd& x) {
    return Eigen::MatrixXd((0.5 * x.array().cos()).matrix().asDiagonal());
  };
  EXPECT_NEAR(lipschitz_jacobian(exact, box(4, M_PI), random), L, 1e-8);
}

TEST(Lipschitz, RandomSamplingIsDeterministicAndInsideTheBox) {
  Sampling random;
  random.samples = 100;
  random.seed = 7;
  const auto a = sample_box(box(3, 2.0), random);
  const auto b = sample_box(box(3, 2.0), random);
  ASSERT_EQ(a.size(), 100u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i], b[i]);
    EXPECT_LE(a[i].cwiseAbs().maxCoeff(), 2.0);
  }
  random.seed = 8;
  EXPECT_NE(sample_box(box(3, 2.0), random)[0], a[0]);
}

TEST(Lipschitz, UncertaintyBoundsOfAKnownPerturbation) {
  Eigen::MatrixXd A0(2, 2);
  A0 << 0, 1, -2, -0.5;
  Eigen::MatrixXd E(2, 2);
  E << 0, 0, 3, 4;  // ‖E‖₂ = ‖E‖_F = 5.
  // Eq. (29) with A(x) = A0 + x₁E: ‖x₁E‖_F / ‖x‖ <= 5, with equality along x = (t, 0).
  Sampling grid;
  grid.scheme = Sampling::Scheme::Grid;
  grid.points_per_axis = 5;
  const MatrixField A_of_x = [&](const Eigen::VectorXd& x) {
    return Eigen::MatrixXd(A0 + x(0) * E);
  };
  EXPECT_NEAR(uncertainty_bound_eq29(A_of_x, A0, box(2, 1.0), grid), 5.0, 1e-6);
  // ‖A(θ) − A0‖₂ over θ ∈ [0, 2]: 2·5 = 10, at the grid end point.
  const MatrixField A_of_theta = [&](const Eigen::VectorXd& theta) {
    return Eigen::MatrixXd(A0 + theta(0) * E);
  };
  BoxDomain payload{Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 2.0)};
  EXPECT_NEAR(uncertainty_bound_spectral(A_of_theta, A0, payload, grid), 10.0, 1e-12);
}

}  // namespace
}  // namespace hinfmc::synthesis
