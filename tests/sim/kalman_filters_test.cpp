// The Kalman filters against properties computed independently: the covariance steps keep
// P a covariance, the linear-Gaussian filter reaches the Riccati solution, the UKF is the
// EKF where both are exact, the unscented transform integrates quadratics exactly, and
// every estimator sees the measurements of the one information pattern (sim/estimators.hpp).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "hinfmc/sim/estimators.hpp"
#include "tests/support/riccati.hpp"

namespace hinfmc::sim {
namespace {

using hinfmc::testing::a_posteriori;
using hinfmc::testing::a_priori_dare;

constexpr double kDt = 0.01;

/// The arm-like vertices of estimators_test.cpp.
NlpvModel test_model() {
  NlpvModel m;
  m.A1 << 0, 1, 0, 0, -25, -0.7, 27, 0.9, 0, 0, 0, 1, 34, 1.8, -100, -3;
  m.A2 << 0, 1, 0, 0, -22, -0.4, 0, 0.4, 0, 0, 0, 1, 46, 0.9, 0, -1.5;
  m.B = InputMatrix::Identity(4, 4);
  m.phi_gain = 0.5;
  return m;
}

/// A linear model with one vertex A for both A1 and A2 (so ρ does not matter).
NlpvModel linear_model(const StateMatrix& A) {
  NlpvModel m;
  m.A1 = A;
  m.A2 = A;
  m.B = InputMatrix::Identity(4, 4);
  m.phi_gain = 0;
  return m;
}

OutputMatrix full_output() {
  return OutputMatrix::Identity(4, 4);
}

/// Rows selecting θ1 and θ2 (states 0 and 2).
OutputMatrix angles_output() {
  OutputMatrix C = OutputMatrix::Zero(2, 4);
  C(0, 0) = 1;
  C(1, 2) = 1;
  return C;
}

bool same_bits(const State& a, const State& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * kStates) == 0;
}

double min_eigenvalue(const StateMatrix& P) {
  const StateMatrix symmetric = 0.5 * (P + P.transpose());
  return Eigen::SelfAdjointEigenSolver<StateMatrix>(symmetric, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

double spectral_norm(const StateMatrix& P) {
  return Eigen::JacobiSVD<StateMatrix>(P).singularValues()[0];
}

/// Random symmetric PSD P = Q diag(λ) Qᵀ: Q Haar-like orthogonal, λ spread over up to 8
/// decades (condition number up to 1e8) at an overall scale of 1e-6..1e2, and in a quarter of
/// the draws 1 to 3 eigenvalues exactly zero (rank-deficient P: the hard case for PSD).
StateMatrix random_covariance(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  StateMatrix G;
  for (int i = 0; i < 16; ++i) G(i) = normal(rng);
  const StateMatrix Q = Eigen::HouseholderQR<StateMatrix>(G).householderQ();
  const double scale = std::pow(10.0, -6.0 + 8.0 * unit(rng));
  const double decades = 8.0 * unit(rng);
  State lambda;
  lambda[0] = scale;
  lambda[1] = scale * std::pow(10.0, -decades);
  for (int i = 2; i < kStates; ++i) lambda[i] = scale * std::pow(10.0, -decades * unit(rng));
  if (unit(rng) < 0.25) {
    const int zeros = 1 + static_cast<int>(3 * unit(rng));
    for (int i = 0; i < zeros; ++i) lambda[kStates - 1 - i] = 0;
  }
  const StateMatrix P = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (P + P.transpose());  // a symmetric input, as the filters keep it
}

TEST(CovarianceSteps, DiscretePropagationAndJosephUpdateKeepPSymmetricPositiveSemidefinite) {
  // The documented promise: P⁻ = ΦPΦᵀ + q_d I and the Joseph update are congruences plus
  // PSD terms, so a covariance stays a covariance to rounding for any Φ, q_d, C and r —
  // including rank-deficient and badly conditioned P. The paper's Euler step
  // P + Δt(FP + PFᵀ + qI) = ΦPΦᵀ + Δt q I − Δt²FPFᵀ subtracts a PSD term and goes indefinite
  // (counted here on the same draws, to document why it is not used). Draws: Φ = I + ΔtF with
  // ‖F‖₂ ~ U(0, 100), q_d = 0 in a tenth of them and log-uniform on [1e-12, 1e-2] otherwise,
  // C full or angles, r log-uniform on [1e-8, 1].
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int draws = 10000;
  int euler_indefinite = 0;
  double worst_asymmetry = 0, worst_negative = 0;          // against the scales asserted on
  double worst_own_asymmetry = 0, worst_own_negative = 0;  // against |P_out|, |P_in| (shown)
  double worst_euler = 0;                                  // -λmin / ‖P‖ of the Euler step
  for (int draw = 0; draw < draws; ++draw) {
    const StateMatrix P = random_covariance(rng);
    StateMatrix G;
    for (int i = 0; i < 16; ++i) G(i) = normal(rng);
    const StateMatrix F = (100.0 * unit(rng) / spectral_norm(G)) * G;
    const StateMatrix Phi = StateMatrix::Identity() + kDt * F;
    const double q_d = unit(rng) < 0.1 ? 0.0 : std::pow(10.0, -12.0 + 10.0 * unit(rng));
    const OutputMatrix C = unit(rng) < 0.5 ? full_output() : angles_output();
    const double r = std::pow(10.0, -8.0 * unit(rng));
    Output y(C.rows());
    for (Eigen::Index i = 0; i < y.size(); ++i) y[i] = normal(rng);
    State x = State::Zero();

    // Rounding scales with the operands: the asymmetry is measured against the larger of
    // the covariance a step is given and the one it returns (an update with a tiny r shrinks
    // P by up to 1e7, so against its output alone the rounding would look 1e7 times larger).
    const StateMatrix P_pred = propagate_covariance(P, Phi, q_d);
    StateMatrix P_post = P_pred;
    joseph_update(x, P_post, C, r, y);
    const StateMatrix* given[] = {&P, &P_pred};
    const StateMatrix* returned[] = {&P_pred, &P_post};
    for (int stage = 0; stage < 2; ++stage) {
      const StateMatrix& Pk = *returned[stage];
      const double norm = spectral_norm(Pk);
      const double scale = std::max(spectral_norm(*given[stage]), norm);
      const double asymmetry = (Pk - Pk.transpose()).cwiseAbs().maxCoeff() / scale;
      const double negative = -min_eigenvalue(Pk) / std::max(1.0, norm);
      worst_asymmetry = std::max(worst_asymmetry, asymmetry);
      worst_negative = std::max(worst_negative, negative);
      worst_own_asymmetry =
          std::max(worst_own_asymmetry, (Pk - Pk.transpose()).cwiseAbs().maxCoeff() / norm);
      worst_own_negative = std::max(worst_own_negative, -min_eigenvalue(Pk) / scale);
      ASSERT_LE(asymmetry, 1e-12) << "draw " << draw << (stage ? " after update" : " predicted");
      ASSERT_LE(negative, 1e-12) << "draw " << draw << (stage ? " after update" : " predicted");
    }
    ASSERT_TRUE(x.allFinite()) << "draw " << draw;

    // The Euler step with the same per-step noise q_d = Δt·q.
    const StateMatrix P_euler =
        P + kDt * (F * P + P * F.transpose() + (q_d / kDt) * StateMatrix::Identity());
    const double euler_norm = spectral_norm(P_euler);
    if (-min_eigenvalue(P_euler) > 1e-12 * std::max(1.0, euler_norm)) ++euler_indefinite;
    worst_euler = std::max(worst_euler, -min_eigenvalue(P_euler) / euler_norm);
  }
  EXPECT_GT(euler_indefinite, 0);
  std::printf(
      "%d draws: worst |P - P^T| / max(|P_in|, |P_out|) = %.2e (/ |P_out| alone: %.2e), worst "
      "-lambda_min / max(1, |P_out|) = %.2e (/ max(|P_in|, |P_out|): %.2e); the Euler step "
      "went indefinite in %d draws (worst -lambda_min / |P| = %.2e)\n",
      draws, worst_asymmetry, worst_own_asymmetry, worst_negative, worst_own_negative,
      euler_indefinite, worst_euler);
}

TEST(EkfDiscrete, LinearGaussianCovarianceConvergesToTheRiccatiSolution) {
  // With Φ(x) = 0 and one vertex the discrete EKF is the Kalman filter of
  // x_{k+1} = (I + ΔtA)x_k + ΔtBu_k + w_k, and its P (a posteriori) must converge to the
  // stabilizing DARE solution — computed here by doubling, not by a Kalman recursion. P does
  // not depend on y for a linear model, so the measurements are arbitrary. Two A: test_model's
  // A1, whose Euler map I + ΔtA1 is slightly unstable (|μ| = 1.00004: the Riccati solution
  // still exists, Q_d being full rank), and the same arm with more joint damping, whose Euler
  // map is stable.
  StateMatrix damped = test_model().A1;
  damped(1, 1) = -5;
  damped(3, 3) = -8;
  for (const StateMatrix& A : {test_model().A1, damped}) {
    const StateMatrix Phi = StateMatrix::Identity() + kDt * A;
    const double spectral_radius =
        Eigen::EigenSolver<StateMatrix>(Phi).eigenvalues().cwiseAbs().maxCoeff();
    for (const OutputMatrix& C : {full_output(), angles_output()}) {
      const int p = static_cast<int>(C.rows());
      DiscreteFilterOptions options;
      options.noise.q_d = 2.5e-9;
      options.noise.r = 9e-6;
      const Eigen::MatrixXd Q = options.noise.q_d * Eigen::MatrixXd::Identity(4, 4);
      const Eigen::MatrixXd R = options.noise.r * Eigen::MatrixXd::Identity(p, p);
      const Eigen::MatrixXd Cd = C;
      const Eigen::MatrixXd X = a_priori_dare(Phi, Cd, Q, R);
      const Eigen::MatrixXd P_inf = a_posteriori(X, Cd, R);
      // The helper's own check: X is a fixed point of the Riccati map, P∞ is PD.
      const double residual = (Eigen::MatrixXd(Phi) * P_inf * Phi.transpose() + Q - X).norm();
      ASSERT_LE(residual, 1e-13 * X.norm()) << "p = " << p;
      ASSERT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P_inf).eigenvalues().minCoeff(), 0);

      DiscreteExtendedKalmanFilter ekf(linear_model(A), C, kDt, options);
      ekf.reset(State::Ones(), Output::Zero(p));
      std::mt19937_64 rng(7);
      std::normal_distribution<double> normal;
      auto relative_error = [&] {
        return (Eigen::MatrixXd(ekf.covariance()) - P_inf).cwiseAbs().maxCoeff() /
               P_inf.cwiseAbs().maxCoeff();
      };
      const int steps = 5000;
      int within_from = -1;  // the step from which the error stayed below 1e-9
      for (int k = 0; k < steps; ++k) {
        Output y(p);
        for (int i = 0; i < p; ++i) y[i] = normal(rng);
        ekf.step(0.3, Input::Constant(4, std::sin(0.02 * k)), y);
        if (relative_error() > 1e-9)
          within_from = -1;
        else if (within_from < 0)
          within_from = k + 1;
      }
      EXPECT_LE(relative_error(), 1e-9) << "p = " << p;
      std::printf(
          "rho(I + dt A) = %.6f, p = %d: diag(P_inf) = %.6e %.6e %.6e %.6e; after %d steps "
          "max|P - P_inf| / max|P_inf| = %.2e (within 1e-9 from step %d on)\n",
          spectral_radius, p, P_inf(0, 0), P_inf(1, 1), P_inf(2, 2), P_inf(3, 3), steps,
          relative_error(), within_from);
    }
  }
}

// The adaptive EKF on a linear-Gaussian plant that is exactly the filters' model (the Euler
// map of a damped arm-like A, Φ = 0): x_{k+1} = (I + ΔtA)x_k + ΔtBu_k + w_k, w ~ N(0, Q),
// y = x + v, v ~ N(0, rI). The matched Kalman filter knows Q; the adaptive one starts from
// Q/100 and must estimate it from its innovations. Its steady MSE (after the window and the
// transient) must come within 20 % of the matched filter's, on the same noise; the filter
// that keeps Q/100 is the control (it must be clearly worse, or the test proves nothing).
TEST(AdaptiveEkf, FromAHundredfoldTooSmallQItsSteadyErrorComesWithinTwentyPercentOfMatched) {
  StateMatrix A = test_model().A1;
  A(1, 1) = -5;
  A(3, 3) = -8;
  const NlpvModel model = linear_model(A);
  DiscreteFilterOptions matched;
  matched.noise.q_d = 1e-6;
  matched.noise.r = 1e-4;
  matched.prediction = Prediction::Euler;
  DiscreteFilterOptions small = matched;
  small.noise.q_d = matched.noise.q_d / 100;
  AdaptiveFilterOptions adaptive;
  adaptive.filter = small;
  adaptive.window = 100;
  DiscreteExtendedKalmanFilter kf(model, full_output(), kDt, matched);
  DiscreteExtendedKalmanFilter mistuned(model, full_output(), kDt, small);
  AdaptiveExtendedKalmanFilter aekf(model, full_output(), kDt, adaptive);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  State x = State::Zero();
  const Output y0 = x + std::sqrt(matched.noise.r) * Output::Zero(4);
  kf.reset(x, y0);
  mistuned.reset(x, y0);
  aekf.reset(x, y0);
  const int steps = 40000, burn_in = 2000;
  double mse_kf = 0, mse_mistuned = 0, mse_aekf = 0;
  for (int k = 0; k < steps; ++k) {
    const Input u = Input::Constant(4, std::sin(0.02 * k));
    State w;
    for (int j = 0; j < kStates; ++j) w[j] = std::sqrt(matched.noise.q_d) * normal(rng);
    x = x + kDt * (A * x + model.B * u) + w;
    Output y(4);
    for (int j = 0; j < kStates; ++j) y[j] = x[j] + std::sqrt(matched.noise.r) * normal(rng);
    kf.step(0.3, u, y);
    mistuned.step(0.3, u, y);
    aekf.step(0.3, u, y);
    if (k < burn_in) continue;
    mse_kf += (x - kf.estimate()).squaredNorm();
    mse_mistuned += (x - mistuned.estimate()).squaredNorm();
    mse_aekf += (x - aekf.estimate()).squaredNorm();
  }
  ASSERT_TRUE(aekf.adapted());
  std::printf(
      "steady MSE: matched %.4e, adaptive %.4e (%.3f x), Q/100 kept %.4e (%.3f x); "
      "diag(Q_hat)/q = %.2f %.2f %.2f %.2f\n",
      mse_kf, mse_aekf, mse_aekf / mse_kf, mse_mistuned, mse_mistuned / mse_kf,
      aekf.process_covariance()(0, 0) / matched.noise.q_d,
      aekf.process_covariance()(1, 1) / matched.noise.q_d,
      aekf.process_covariance()(2, 2) / matched.noise.q_d,
      aekf.process_covariance()(3, 3) / matched.noise.q_d);
  EXPECT_LE(mse_aekf, 1.2 * mse_kf);
  EXPECT_GT(mse_mistuned, 1.5 * mse_kf);
  // Q̂ is a covariance.
  EXPECT_GE(min_eigenvalue(aekf.process_covariance()), -1e-18);
}

// The window: Q̂ = Ĉ_Δx + P_k − Φ P_{k−1} Φᵀ with Ĉ_Δx the mean of the last N corrections'
// outer products (negative eigenvalues set to 0, plus the floor kAdaptiveQFloor × the initial
// Q), recomputed here by a second, plain
// implementation of the same filter (dynamic-size Eigen, an explicit inverse).
TEST(AdaptiveEkf, ItsQMatchesTheCovarianceOfItsWindowedCorrections) {
  const NlpvModel model = linear_model(test_model().A2);
  AdaptiveFilterOptions options;
  options.filter.noise.q_d = 1e-7;
  options.filter.noise.r = 1e-4;
  options.filter.prediction = Prediction::Euler;
  options.window = 5;
  for (const OutputMatrix& C : {full_output(), angles_output()}) {
    const int p = static_cast<int>(C.rows());
    AdaptiveExtendedKalmanFilter aekf(model, C, kDt, options);
    aekf.reset(State::Ones(), Output::Zero(p));
    std::mt19937_64 rng(3);
    std::normal_distribution<double> normal;
    std::vector<Eigen::VectorXd> corrections;
    Eigen::VectorXd x_hat = Eigen::VectorXd::Ones(4);
    Eigen::MatrixXd P = options.filter.p0 * Eigen::MatrixXd::Identity(4, 4);
    Eigen::MatrixXd Q = options.filter.noise.Q_d();
    const Eigen::MatrixXd Cd = C;
    const Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(4, 4) + kDt * model.A(0.3);
    for (int k = 0; k < 30; ++k) {
      const Input u = Input::Constant(4, std::sin(0.1 * k));
      Eigen::VectorXd y(p);
      for (int i = 0; i < p; ++i) y[i] = 0.1 * normal(rng);
      const Eigen::MatrixXd propagated = Phi * P * Phi.transpose();
      x_hat = Phi * x_hat + kDt * (model.B * u);
      P = propagated + Q;
      const Eigen::MatrixXd S =
          Cd * P * Cd.transpose() + options.filter.noise.r * Eigen::MatrixXd::Identity(p, p);
      const Eigen::MatrixXd K = P * Cd.transpose() * S.inverse();
      const Eigen::VectorXd dx = K * (y - Cd * x_hat);
      x_hat += dx;
      const Eigen::MatrixXd I_KC = Eigen::MatrixXd::Identity(4, 4) - K * Cd;
      P = I_KC * P * I_KC.transpose() + options.filter.noise.r * K * K.transpose();
      corrections.push_back(dx);
      aekf.step(0.3, u, Output(y));
      // The two differ in rounding only (an explicit inverse against a fixed-size one).
      ASSERT_LE((Eigen::VectorXd(aekf.estimate()) - x_hat).cwiseAbs().maxCoeff(), 1e-10)
          << "step " << k;
      ASSERT_EQ(aekf.adapted(), corrections.size() >= 5u) << "step " << k;
      if (corrections.size() < 5u) continue;
      Eigen::MatrixXd C_dx = Eigen::MatrixXd::Zero(4, 4);
      for (std::size_t i = corrections.size() - 5; i < corrections.size(); ++i)
        C_dx += corrections[i] * corrections[i].transpose() / 5.0;
      const Eigen::MatrixXd raw = C_dx + P - propagated;
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (raw + raw.transpose()));
      Q = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).asDiagonal() *
              eigen.eigenvectors().transpose() +
          kAdaptiveQFloor * Eigen::MatrixXd(options.filter.noise.Q_d());
      EXPECT_LE((Eigen::MatrixXd(aekf.process_covariance()) - Q).cwiseAbs().maxCoeff(),
                1e-9 * Q.cwiseAbs().maxCoeff() + 1e-22)
          << "step " << k;
      EXPECT_GE(min_eigenvalue(aekf.process_covariance()), -1e-18);
    }
  }
}

// With one mode the IMM's mixing is the identity and its estimate the mode's: the discrete
// EKF, on the nonlinear model, for every prediction and both output patterns.
TEST(Imm, WithOneModeItIsTheDiscreteEkf) {
  for (Prediction prediction : {Prediction::Euler, Prediction::Rk4, Prediction::Exact})
    for (const OutputMatrix& C : {full_output(), angles_output()}) {
      const int p = static_cast<int>(C.rows());
      DiscreteFilterOptions filter;
      filter.noise.q_d = 1e-6;
      filter.noise.r = 1e-4;
      filter.prediction = prediction;
      ImmOptions imm_options;
      imm_options.filter = filter;
      imm_options.models = {test_model()};
      imm_options.transition = Eigen::MatrixXd::Ones(1, 1);
      imm_options.initial = Eigen::VectorXd::Ones(1);
      InteractingMultipleModelFilter imm(C, kDt, imm_options);
      DiscreteExtendedKalmanFilter ekf(test_model(), C, kDt, filter);
      imm.reset(State::Constant(0.3), Output::Zero(p));
      ekf.reset(State::Constant(0.3), Output::Zero(p));
      std::mt19937_64 rng(5);
      std::normal_distribution<double> normal;
      double worst = 0;
      for (int k = 0; k < 1000; ++k) {
        Output y(p);
        for (int i = 0; i < p; ++i) y[i] = std::sin(0.01 * k * (i + 1)) + 0.01 * normal(rng);
        const Input u = Input::Constant(4, std::sin(0.02 * k));
        const IntervalSchedule rho(0.5 + 0.5 * std::sin(kDt * k),
                                   0.5 + 0.5 * std::sin(kDt * (k + 0.5)),
                                   0.5 + 0.5 * std::sin(kDt * (k + 1)));
        imm.step(rho, u, y);
        ekf.step(rho, u, y);
        worst = std::max(worst, (imm.estimate() - ekf.estimate()).cwiseAbs().maxCoeff());
        ASSERT_EQ(imm.mode_probabilities()[0], 1.0);
      }
      EXPECT_LE(worst, 1e-12) << "p = " << p;
    }
}

TEST(Ukf, EqualsTheDiscreteEkfOnALinearModel) {
  // For a linear map F(x) = Φx + c the sigma-point mean and covariance are exactly Φx̂ + c and
  // ΦPΦᵀ whatever α, β, κ, and the update is the same Joseph update: the UKF and the
  // discrete EKF must agree to rounding. A varying ρ keeps the model linear in x. Two
  // measurement sources: arbitrary i.i.d. y ~ U(−1, 1) (large innovations, |x̂| up to ~1e2)
  // and a simulated trajectory of the same model with the matched noise (|x̂| of order 1).
  NlpvModel model = test_model();
  model.phi_gain = 0;
  for (bool arbitrary : {true, false})
    for (const OutputMatrix& C : {full_output(), angles_output()})
      for (double alpha : {1e-3, 1.0}) {
        const int p = static_cast<int>(C.rows());
        UnscentedOptions ukf_options;
        ukf_options.alpha = alpha;
        DiscreteExtendedKalmanFilter ekf(model, C, kDt, ukf_options.filter);
        UnscentedKalmanFilter ukf(model, C, kDt, ukf_options);
        const State x_hat0(1, -0.5, 0.7, 0.2);
        std::mt19937_64 rng(99);
        std::normal_distribution<double> normal;
        std::uniform_real_distribution<double> uniform(-1.0, 1.0);
        State x = State::Zero();
        Output y = C * x;
        ekf.reset(x_hat0, y);
        ukf.reset(x_hat0, y);
        double estimate_error = 0, covariance_error = 0, estimate_scale = 0;
        for (int k = 0; k < 1000; ++k) {
          const double t = k * kDt;
          const Input u = Input::Constant(4, std::sin(2 * t) + 0.1 * normal(rng));
          const double rho = 0.5 + 0.5 * std::sin(t);
          if (arbitrary) {
            for (int i = 0; i < p; ++i) y[i] = uniform(rng);
          } else {
            for (int i = 0; i < kStates; ++i) x[i] += kDt * 5e-3 * normal(rng);
            x += kDt * model.derivative(x, rho, u);
            y = C * x;
            for (int i = 0; i < p; ++i) y[i] += 3e-3 * normal(rng);
          }
          ekf.step(rho, u, y);
          ukf.step(rho, u, y);
          ASSERT_TRUE(ukf.estimate().allFinite()) << "step " << k;
          estimate_error =
              std::max(estimate_error, (ukf.estimate() - ekf.estimate()).cwiseAbs().maxCoeff());
          covariance_error = std::max(covariance_error,
                                      (ukf.covariance() - ekf.covariance()).cwiseAbs().maxCoeff());
          estimate_scale = std::max(estimate_scale, ekf.estimate().cwiseAbs().maxCoeff());
        }
        const std::string where = std::string(arbitrary ? "arbitrary y" : "trajectory y") +
                                  ", p = " + std::to_string(p) +
                                  ", alpha = " + std::to_string(alpha);
        EXPECT_LE(estimate_error, 1e-10) << where;
        EXPECT_LE(covariance_error, 1e-10) << where;
        std::printf("%s: max |x_ukf - x_ekf| = %.2e (max |x| = %.2e), max |P_ukf - P_ekf| = %.2e\n",
                    where.c_str(), estimate_error, estimate_scale, covariance_error);
      }
}

TEST(UnscentedTransform, MeanOfAQuadraticIsExactAndTheIdentityIsReturned) {
  // For g_i(x) = a_i + B_i x + xᵀH_i x and x ~ N(μ, Σ): E[g_i] = a_i + B_iμ + μᵀH_iμ +
  // tr(H_iΣ) (the second moment E[xxᵀ] = Σ + μμᵀ). The symmetric sigma-point set matches
  // the first two moments, so its mean is exact for any α, κ.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  State mu, a;
  StateMatrix B, L, H[kStates];
  for (int i = 0; i < kStates; ++i) {
    mu[i] = normal(rng);
    a[i] = normal(rng);
  }
  for (int i = 0; i < 16; ++i) {
    B(i) = normal(rng);
    L(i) = normal(rng);
  }
  const StateMatrix Sigma = L * L.transpose() + 0.1 * StateMatrix::Identity();
  for (StateMatrix& Hi : H) {
    StateMatrix M;
    for (int i = 0; i < 16; ++i) M(i) = normal(rng);
    Hi = 0.5 * (M + M.transpose());
  }
  auto quadratic = [&](const State& x) {
    State g = a + B * x;
    for (int i = 0; i < kStates; ++i) g[i] += x.dot(H[i] * x);
    return g;
  };
  State exact = a + B * mu;
  for (int i = 0; i < kStates; ++i) exact[i] += mu.dot(H[i] * mu) + (H[i] * Sigma).trace();

  UnscentedOptions defaults, wide;
  wide.alpha = 1.0;
  wide.kappa = 1.0;
  for (const UnscentedOptions& options : {defaults, wide}) {
    const SigmaPointWeights w(options);
    // The rounding floor of any sigma-point mean: the 2n evaluations g(χ_i) each carry an
    // error of about ε|g(χ_i)|, and the mean weighs them by W = 1/(2(n + λ)) = 1/(2α²(n + κ)),
    // 1.25e5 for the default α = 1e-3 — so the mean cannot be better than ~2n·W·ε·max|g(χ)|
    // (1e-10 relative here) whatever the implementation. The tolerance is 1e-10 relative or
    // four times that floor, whichever is larger (the floor matters for α = 1e-3 only).
    const StateMatrix S = w.spread * StateMatrix(Eigen::LLT<StateMatrix>(Sigma).matrixL());
    double largest_g = quadratic(mu).cwiseAbs().maxCoeff();
    for (int i = 0; i < kStates; ++i)
      for (double sign : {1.0, -1.0})
        largest_g =
            std::max(largest_g, quadratic(State(mu + sign * S.col(i))).cwiseAbs().maxCoeff());
    const double floor = 2 * kStates * w.other * std::numeric_limits<double>::epsilon() * largest_g;
    const double tolerance = std::max(1e-10 * exact.cwiseAbs().maxCoeff(), 4 * floor);

    State mean;
    StateMatrix covariance;
    ASSERT_TRUE(unscented_transform(mu, Sigma, w, quadratic, mean, covariance));
    const double error = (mean - exact).cwiseAbs().maxCoeff();
    EXPECT_LE(error, tolerance) << "alpha = " << options.alpha;

    auto identity = [](const State& x) { return x; };
    ASSERT_TRUE(unscented_transform(mu, Sigma, w, identity, mean, covariance));
    const double mean_error = (mean - mu).cwiseAbs().maxCoeff() / mu.cwiseAbs().maxCoeff();
    const double covariance_error =
        (covariance - Sigma).cwiseAbs().maxCoeff() / Sigma.cwiseAbs().maxCoeff();
    EXPECT_LE(mean_error, 1e-10) << "alpha = " << options.alpha;
    EXPECT_LE(covariance_error, 1e-10) << "alpha = " << options.alpha;
    std::printf(
        "alpha = %g, kappa = %g: quadratic mean rel. error %.2e (rounding floor %.2e, "
        "tolerance %.2e, relative to max|E g| = %.2e); identity: mean %.2e, covariance %.2e\n",
        options.alpha, options.kappa, error / exact.cwiseAbs().maxCoeff(),
        floor / exact.cwiseAbs().maxCoeff(), tolerance / exact.cwiseAbs().maxCoeff(),
        exact.cwiseAbs().maxCoeff(), mean_error, covariance_error);
  }
  // Not a Cholesky-factorable covariance: refused, outputs untouched.
  State mean = State::Constant(7);
  StateMatrix covariance = StateMatrix::Constant(7);
  EXPECT_FALSE(
      unscented_transform(mu, -Sigma, SigmaPointWeights(defaults), quadratic, mean, covariance));
  EXPECT_EQ(mean, State::Constant(7));
  EXPECT_EQ(covariance, StateMatrix::Constant(7));
}

/// The scaled unscented transform of the Euler map F(χ) = χ + Δt(A(ρ)χ + Bu + a sin χ),
/// summed directly over the 2n + 1 sigma points in long double (64-bit mantissa): a reference
/// whose rounding, amplified by the weights ~1/α², stays near 1e-19/α² = 1e-13 for α = 1e-3.
void long_double_sigma_prediction(const NlpvModel& model, double rho, const Input& u,
                                  const State& x_hat, const StateMatrix& P,
                                  const UnscentedOptions& o, State& mean, StateMatrix& covariance) {
  using Vector = Eigen::Matrix<long double, kStates, 1>;
  using Matrix = Eigen::Matrix<long double, kStates, kStates>;
  const long double n = kStates, alpha = o.alpha, kappa = o.kappa, beta = o.beta;
  const long double lambda = alpha * alpha * (n + kappa) - n;
  const long double W0m = lambda / (n + lambda), W0c = W0m + 1 - alpha * alpha + beta;
  const long double Wi = 1 / (2 * (n + lambda));
  const Matrix L = Eigen::LLT<Matrix>(P.cast<long double>()).matrixL();
  const Matrix S = std::sqrt(n + lambda) * L;
  const Matrix A = model.A(rho).cast<long double>();
  const Vector Bu = (model.B * u).cast<long double>();
  const long double dt = kDt, a = model.phi_gain;
  auto F = [&](const Vector& chi) {
    Vector sine;
    for (int j = 0; j < kStates; ++j) sine[j] = std::sin(chi[j]);
    return Vector(chi + dt * (A * chi + Bu + a * sine));
  };
  std::vector<Vector> points = {F(x_hat.cast<long double>())};
  for (int i = 0; i < kStates; ++i) {
    points.push_back(F(x_hat.cast<long double>() + S.col(i)));
    points.push_back(F(x_hat.cast<long double>() - S.col(i)));
  }
  Vector m = W0m * points[0];
  for (std::size_t i = 1; i < points.size(); ++i) m += Wi * points[i];
  Matrix c = W0c * (points[0] - m) * (points[0] - m).transpose();
  for (std::size_t i = 1; i < points.size(); ++i)
    c += Wi * (points[i] - m) * (points[i] - m).transpose();
  mean = m.cast<double>();
  covariance = c.cast<double>();
}

TEST(Ukf, ClosedFormPredictionIsTheUnscentedTransformOfTheEulerMap) {
  // UnscentedKalmanFilter::predict() takes the sigma points apart analytically (odd and even
  // parts of sin(x̂ ± s)); it must equal the unscented transform of the nonlinear Euler map.
  // Compared with a long-double direct sum (accurate to ~1e-13 even for α = 1e-3) at a
  // non-diagonal P reached after a few filter steps, and with unscented_transform() itself.
  const NlpvModel model = test_model();  // Φ(x) = 0.5 sin x: nonlinear
  for (const OutputMatrix& C : {full_output(), angles_output()})
    for (double alpha : {1e-3, 1.0}) {
      UnscentedOptions options;
      options.alpha = alpha;
      UnscentedKalmanFilter ukf(model, C, kDt, options);
      const int p = static_cast<int>(C.rows());
      ukf.reset(State(1.2, -0.4, 2.5, 0.3), Output::Zero(p));
      Output y(p);
      for (int k = 0; k < 3; ++k) {
        for (int i = 0; i < p; ++i) y[i] = 0.1 * (k + 1) - 0.2 * i;
        ukf.step(0.4, Input::Constant(4, 0.5), y);
      }
      const double rho = 0.7;
      const Input u = Input::Constant(4, -0.3);
      State mean, reference_mean, generic_mean;
      StateMatrix covariance, reference_covariance, generic_covariance;
      ASSERT_TRUE(ukf.predict(rho, u, mean, covariance));
      long_double_sigma_prediction(model, rho, u, ukf.estimate(), ukf.covariance(), options,
                                   reference_mean, reference_covariance);
      const StateMatrix A = model.A(rho);
      const State Bu = model.B * u;
      auto euler_map = [&](const State& chi) {
        return State(chi + kDt * (A * chi + Bu + model.phi(chi)));
      };
      ASSERT_TRUE(unscented_transform(ukf.estimate(), ukf.covariance(), SigmaPointWeights(options),
                                      euler_map, generic_mean, generic_covariance));
      const double mean_scale = reference_mean.cwiseAbs().maxCoeff();
      const double covariance_scale = reference_covariance.cwiseAbs().maxCoeff();
      const double mean_error = (mean - reference_mean).cwiseAbs().maxCoeff() / mean_scale;
      const double covariance_error =
          (covariance - reference_covariance).cwiseAbs().maxCoeff() / covariance_scale;
      const double generic_mean_error =
          (generic_mean - reference_mean).cwiseAbs().maxCoeff() / mean_scale;
      const double generic_covariance_error =
          (generic_covariance - reference_covariance).cwiseAbs().maxCoeff() / covariance_scale;
      EXPECT_LE(mean_error, 1e-12) << "p = " << p << ", alpha = " << alpha;
      EXPECT_LE(covariance_error, 1e-12) << "p = " << p << ", alpha = " << alpha;
      // The generic transform sums 2n evaluations of F weighted by W = 1/(2α²n): its rounding
      // floor is ~2n·W·ε = ε/α² relative (2e-10 for α = 1e-3); allowed four times that.
      const double generic_tolerance =
          std::max(1e-12, 4 * std::numeric_limits<double>::epsilon() / (alpha * alpha));
      EXPECT_LE(generic_mean_error, generic_tolerance) << "p = " << p << ", alpha = " << alpha;
      EXPECT_LE(generic_covariance_error, generic_tolerance)
          << "p = " << p << ", alpha = " << alpha;
      std::printf(
          "p = %d, alpha = %g: predict() vs long-double sum: mean %.2e, covariance %.2e; "
          "unscented_transform(): mean %.2e, covariance %.2e (relative)\n",
          p, alpha, mean_error, covariance_error, generic_mean_error, generic_covariance_error);
    }
}

using EstimatorFactory = std::function<std::unique_ptr<Estimator>(const OutputMatrix&)>;

struct NamedFactory {
  std::string name;
  EstimatorFactory make;
};

std::vector<NamedFactory> every_estimator() {
  const NlpvModel model = test_model();
  return {
      {"hinf",
       [model](const OutputMatrix& C) -> std::unique_ptr<Estimator> {
         // Any gains of full column rank: every measurement then moves the estimate.
         GainMatrix L1 = GainMatrix::Zero(4, C.rows()), L2 = GainMatrix::Zero(4, C.rows());
         for (Eigen::Index j = 0; j < C.rows(); ++j)
           for (int i = 0; i < 4; ++i) {
             L1(i, j) = 10.0 + i + 3.0 * j;
             L2(i, j) = 20.0 - i + 2.0 * j;
           }
         return std::make_unique<HinfObserver>(model, C, L1, L2, kDt);
       }},
      {"paper-ekf",
       [model](const OutputMatrix& C) -> std::unique_ptr<Estimator> {
         return std::make_unique<PaperExtendedKalmanFilter>(model, C, kDt);
       }},
      {"discrete-ekf",
       [model](const OutputMatrix& C) -> std::unique_ptr<Estimator> {
         return std::make_unique<DiscreteExtendedKalmanFilter>(model, C, kDt);
       }},
      {"ukf",
       [model](const OutputMatrix& C) -> std::unique_ptr<Estimator> {
         return std::make_unique<UnscentedKalmanFilter>(model, C, kDt);
       }},
      {"direct",
       [](const OutputMatrix& C) -> std::unique_ptr<Estimator> {
         return std::make_unique<DirectEstimator>(C, kDt);
       }},
  };
}

/// x̂_0..x̂_N of `estimator` on y_0..y_N: reset with y_0, then step k with ρ_k, u_k, y_{k+1}.
std::vector<State> run(Estimator& estimator, const std::vector<Output>& y) {
  std::vector<State> x_hat;
  estimator.reset(State(0.2, -0.1, 0.3, 0.05), y[0]);
  x_hat.push_back(estimator.estimate());
  for (std::size_t k = 0; k + 1 < y.size(); ++k) {
    const double t = static_cast<double>(k) * kDt;
    estimator.step(0.5 + 0.5 * std::sin(t), Input::Constant(4, std::sin(2 * t)), y[k + 1]);
    x_hat.push_back(estimator.estimate());
  }
  return x_hat;
}

TEST(InformationPattern, EveryEstimatorUsesExactlyTheMeasurementsUpToItsOwnSample) {
  // The filtered pattern: x̂_k is a function of y_0..y_k. Two measurement sequences that
  // agree up to k must give bit-identical x̂_0..x̂_k (nothing later leaks in), and changing
  // y_k alone must change x̂_k (the newest sample is used) — for k >= 1; x̂_0 is the prior.
  const int N = 25;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(-0.3, 0.3);
  for (const OutputMatrix& C : {full_output(), angles_output()}) {
    const int p = static_cast<int>(C.rows());
    std::vector<Output> y(N + 1, Output(p));
    for (Output& sample : y)
      for (int i = 0; i < p; ++i) sample[i] = uniform(rng);
    for (const NamedFactory& factory : every_estimator())
      for (int k : {1, 2, 7, 13, N - 1}) {
        const std::string where =
            factory.name + ", p = " + std::to_string(p) + ", k = " + std::to_string(k);
        std::vector<Output> later_differs = y;
        for (int j = k + 1; j <= N; ++j)
          for (int i = 0; i < p; ++i) later_differs[j][i] = uniform(rng);
        std::vector<Output> newest_differs = y;
        newest_differs[k].array() += 0.05;

        const std::unique_ptr<Estimator> a = factory.make(C), b = factory.make(C),
                                         c = factory.make(C);
        const std::vector<State> base = run(*a, y);
        const std::vector<State> later = run(*b, later_differs);
        const std::vector<State> newest = run(*c, newest_differs);
        for (int j = 0; j <= N; ++j) ASSERT_TRUE(base[j].allFinite()) << where << ", j = " << j;
        for (int j = 0; j <= k; ++j)
          EXPECT_TRUE(same_bits(base[j], later[j])) << where << ": x_hat_" << j << " saw y_>" << k;
        EXPECT_FALSE(same_bits(later[k + 1], base[k + 1]))
            << where << ": x_hat_" << k + 1 << " ignores y_" << k + 1;
        for (int j = 0; j < k; ++j)
          EXPECT_TRUE(same_bits(base[j], newest[j])) << where << ": x_hat_" << j << " saw y_" << k;
        EXPECT_FALSE(same_bits(base[k], newest[k]))
            << where << ": x_hat_" << k << " ignores y_" << k;
      }
  }
}

TEST(DirectEstimator, ReadsTheMeasuredStatesAndDifferencesTheAngles) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  const State prior(0.1, 0.2, 0.3, 0.4);
  {
    DirectEstimator direct(full_output(), kDt);
    Output y = Output::Zero(4);
    for (int i = 0; i < 4; ++i) y[i] = uniform(rng);
    direct.reset(prior, y);
    EXPECT_EQ(direct.estimate(), prior);  // x̂_0 is the prior, not y_0
    for (int k = 0; k < 50; ++k) {
      for (int i = 0; i < 4; ++i) y[i] = uniform(rng);
      direct.step(0.5, Input::Zero(4), y);
      EXPECT_TRUE(same_bits(direct.estimate(), State(y))) << "step " << k;
    }
  }
  {
    DirectEstimator direct(angles_output(), kDt);
    Output previous(2);
    previous << uniform(rng), uniform(rng);
    direct.reset(prior, previous);
    for (int k = 0; k < 50; ++k) {
      Output y(2);
      y << uniform(rng), uniform(rng);
      direct.step(0.5, Input::Zero(4), y);
      // The same floating-point expression as the documented backward difference.
      const State expected(y[0], (y[0] - previous[0]) / kDt, y[1], (y[1] - previous[1]) / kDt);
      EXPECT_TRUE(same_bits(direct.estimate(), expected)) << "step " << k;
      previous = y;
    }
  }
}

}  // namespace
}  // namespace hinfmc::sim
