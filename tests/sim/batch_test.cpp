// The batch kernels (sim/batch.hpp) against the single-trial reference classes (Eigen, glibc's
// libm), and their lane independence: a lane's numbers depend on its own inputs only.
#include "hinfmc/sim/batch.hpp"

#include <emmintrin.h>
#include <gtest/gtest.h>
#include <sleef.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "tests/support/batch_agreement.hpp"

namespace hinfmc::sim {
namespace {

using testing::angles;
using testing::compare;
using testing::expect_agreement;
using testing::full;
using testing::gains;
using testing::same_bits;
using testing::test_model;

TEST(Batch, EveryEstimatorFollowsItsReferenceAndKeepsItsLanesApart) {
  const NlpvModel model = test_model();
  const double dt = 0.01;
  for (const OutputMatrix& C : {full(), angles()}) {
    const std::string pattern = C.rows() == 4 ? " (full)" : " (angles)";
    const GainMatrix L1 = gains(C, 20), L2 = gains(C, 30);
    expect_agreement(
        ("hinf" + pattern).c_str(),
        compare([&] { return make_batch_hinf(model, C, L1, L2, dt); },
                [&] { return std::make_unique<HinfObserver>(model, C, L1, L2, dt); }, C, 1000),
        1e-12);
    PaperEkfOptions paper;
    expect_agreement(
        ("paper EKF" + pattern).c_str(),
        compare([&] { return make_batch_paper_ekf(model, C, dt, paper); },
                [&] { return std::make_unique<PaperExtendedKalmanFilter>(model, C, dt, paper); }, C,
                1000),
        1e-12);
    for (bool wrap : {false, true}) {
      DiscreteFilterOptions discrete;
      discrete.noise.q_d = 1e-5;
      discrete.wrap_angles = wrap;
      const std::string tag = pattern + (wrap ? " wrapped" : "");
      expect_agreement(("discrete EKF" + tag).c_str(),
                       compare([&] { return make_batch_discrete_ekf(model, C, dt, discrete); },
                               [&] {
                                 return std::make_unique<DiscreteExtendedKalmanFilter>(model, C, dt,
                                                                                       discrete);
                               },
                               C, 1000),
                       1e-12);
      UnscentedOptions unscented;
      unscented.filter = discrete;
      expect_agreement(
          ("UKF" + tag).c_str(),
          compare([&] { return make_batch_ukf(model, C, dt, unscented); },
                  [&] { return std::make_unique<UnscentedKalmanFilter>(model, C, dt, unscented); },
                  C, 1000),
          1e-12);
    }
    // The rk4 and exact predictions, with the held noise that makes their Q_k = σ²Γ_kΓ_kᵀ, on
    // both input models (the torque one drives rows 2 and 4 only), for every estimator
    // that predicts.
    for (Prediction prediction : {Prediction::Rk4, Prediction::Exact})
      for (InputModel input : {InputModel::Paper, InputModel::Torque}) {
        const NlpvModel m = test_model(input);
        const std::string tag = pattern + (prediction == Prediction::Rk4 ? " rk4" : " exact") +
                                (input == InputModel::Torque ? " torque" : "");
        expect_agreement(
            ("hinf" + tag).c_str(),
            compare([&] { return make_batch_hinf(m, C, L1, L2, dt, prediction); },
                    [&] { return std::make_unique<HinfObserver>(m, C, L1, L2, dt, prediction); }, C,
                    1000),
            1e-12);
        DiscreteFilterOptions discrete;
        discrete.prediction = prediction;
        discrete.noise.q_d = 1e-7;
        discrete.noise.held_variance = 0.25;
        expect_agreement(
            ("discrete EKF" + tag).c_str(),
            compare(
                [&] { return make_batch_discrete_ekf(m, C, dt, discrete); },
                [&] { return std::make_unique<DiscreteExtendedKalmanFilter>(m, C, dt, discrete); },
                C, 1000),
            1e-12);
        UnscentedOptions unscented;
        unscented.filter = discrete;
        expect_agreement(
            ("UKF" + tag).c_str(),
            compare([&] { return make_batch_ukf(m, C, dt, unscented); },
                    [&] { return std::make_unique<UnscentedKalmanFilter>(m, C, dt, unscented); }, C,
                    1000),
            1e-12);
      }
    expect_agreement(("direct" + pattern).c_str(),
                     compare([&] { return make_batch_direct(C, dt); },
                             [&] { return std::make_unique<DirectEstimator>(C, dt); }, C, 1000),
                     0.0);
  }
}

TEST(Batch, ThePaperEkfsClipAndCovarianceBoundFollowTheReference) {
  // A truth of amplitude 5 rad drives the estimate into the clip at ±π, and p_max = 0.05
  // makes the covariance bound scale P at most steps; r = 1e-4 makes the gain large.
  const NlpvModel model = test_model();
  for (const OutputMatrix& C : {full(), angles()}) {
    PaperEkfOptions paper;
    paper.p_max = 0.05;
    paper.r = 1e-4;
    expect_agreement(
        C.rows() == 4 ? "paper EKF clipped and bounded (full)"
                      : "paper EKF clipped and bounded (angles)",
        compare([&] { return make_batch_paper_ekf(model, C, 0.01, paper); },
                [&] { return std::make_unique<PaperExtendedKalmanFilter>(model, C, 0.01, paper); },
                C, 1000, 5.0),
        1e-12);
  }
}

TEST(Batch, ANonFiniteLaneLeavesTheOtherLanesBitForBitAsTheyWere) {
  // Lane 2's measurement turns NaN at step 5 (for the UKF, its covariance then has no
  // Cholesky factor). The other lanes must not notice: every kernel is compared with a run
  // in which no lane is poisoned.
  const NlpvModel model = test_model();
  const OutputMatrix C = angles();
  const GainMatrix L1 = gains(C, 20), L2 = gains(C, 30);
  UnscentedOptions unscented;
  unscented.filter.noise.q_d = 1e-5;
  UnscentedOptions rk4 = unscented, exact = unscented;
  rk4.filter.prediction = Prediction::Rk4;
  exact.filter.prediction = Prediction::Exact;
  rk4.filter.noise.held_variance = exact.filter.noise.held_variance = 1e-4;
  const std::vector<std::function<std::unique_ptr<BatchEstimator>()>> kernels = {
      [&] { return make_batch_hinf(model, C, L1, L2, 0.01); },
      [&] { return make_batch_hinf(model, C, L1, L2, 0.01, Prediction::Rk4); },
      [&] { return make_batch_paper_ekf(model, C, 0.01, PaperEkfOptions{}); },
      [&] { return make_batch_discrete_ekf(model, C, 0.01, unscented.filter); },
      [&] { return make_batch_discrete_ekf(model, C, 0.01, rk4.filter); },
      [&] { return make_batch_discrete_ekf(model, C, 0.01, exact.filter); },
      [&] { return make_batch_ukf(model, C, 0.01, unscented); },
      [&] { return make_batch_ukf(model, C, 0.01, rk4); },
      [&] { return make_batch_ukf(model, C, 0.01, exact); },
      [&] { return make_batch_direct(C, 0.01); }};
  for (std::size_t e = 0; e < kernels.size(); ++e) {
    auto run = [&](bool poisoned) {
      std::unique_ptr<BatchEstimator> kernel = kernels[e]();
      BatchOutput y{};
      kernel->reset(BatchState{}, y);
      std::vector<BatchState> estimates;
      for (int k = 0; k < 50; ++k) {
        for (int l = 0; l < 4; ++l) {
          y[0][l] = 0.3 * std::sin(0.1 * k + l);
          y[1][l] = -0.2 * std::cos(0.1 * k + l);
        }
        if (poisoned && k == 5) y[0][2] = std::nan("");
        kernel->step(Lanes::all(0.5), Input::Constant(4, 0.1), y);
        estimates.push_back(kernel->estimate());
      }
      return estimates;
    };
    const std::vector<BatchState> clean = run(false), poisoned = run(true);
    EXPECT_TRUE(std::isnan(lane_state(poisoned[5], 2).sum())) << "kernel " << e;
    for (std::size_t k = 0; k < clean.size(); ++k)
      for (int l : {0, 1, 3})
        for (int j = 0; j < 4; ++j)
          ASSERT_TRUE(same_bits(lane_state(clean[k], l)[j], lane_state(poisoned[k], l)[j]))
              << "kernel " << e << ", step " << k << ", lane " << l;
  }
}

TEST(Batch, ThePlantFollowsTheReferenceNlpvPlantPerLane) {
  for (InputModel input : {InputModel::Paper, InputModel::Torque})
    for (PlantIntegrator integrator : {PlantIntegrator::RungeKutta4, PlantIntegrator::Euler}) {
      std::array<NlpvModel, 4> truths;
      std::array<ModelUncertainty, 4> deltas;
      for (int l = 0; l < 4; ++l) {
        truths[static_cast<std::size_t>(l)] = test_model(input);
        truths[static_cast<std::size_t>(l)].A1(1, 0) -= l;  // each lane its own vertices
        ModelUncertainty& d = deltas[static_cast<std::size_t>(l)];
        d.delta_A = 0.02 * (l + 1) * StateMatrix::Ones();
        d.time_varying = true;
        d.frequency = 3.0;
        d.phase = 0.4 * l;
      }
      const Schedule rho = [](double t) { return 0.5 + 0.5 * std::sin(t); };
      BatchNlpvPlant batch(truths, deltas, rho, 0.01, integrator);
      BatchState x0{};
      for (int l = 0; l < 4; ++l) set_lane(x0, l, State(0.1 * l, 0.2, -0.3, 0.1));
      batch.reset(x0, 0.0);
      std::vector<NlpvPlant> references;
      for (int l = 0; l < 4; ++l) {
        references.emplace_back(truths[static_cast<std::size_t>(l)],
                                deltas[static_cast<std::size_t>(l)], rho, 0.01, integrator);
        references.back().reset(State(0.1 * l, 0.2, -0.3, 0.1), 0.0);
      }
      const NlpvModel nominal = test_model(input);
      double worst = 0, worst_disturbance = 0;
      for (int k = 0; k < 1000; ++k) {
        const Input u = Input::Constant(4, std::sin(2.0 * 0.01 * k));
        BatchState omega{};
        for (int l = 0; l < 4; ++l) set_lane(omega, l, State::Constant(0.001 * (l - 1.5)));
        const BatchState w = batch.disturbance(nominal, Lanes::all(rho(0.01 * k)), u, omega);
        batch.step(u, omega);
        for (int l = 0; l < 4; ++l) {
          NlpvPlant& reference = references[static_cast<std::size_t>(l)];
          const State w_ref =
              reference.disturbance(nominal, rho(0.01 * k), u, lane_state(omega, l));
          reference.step(u, lane_state(omega, l));
          worst = std::max(
              worst, (lane_state(batch.state(), l) - reference.state()).cwiseAbs().maxCoeff() /
                         std::max(1.0, reference.state().cwiseAbs().maxCoeff()));
          worst_disturbance =
              std::max(worst_disturbance, (lane_state(w, l) - w_ref).cwiseAbs().maxCoeff() /
                                              std::max(1.0, w_ref.cwiseAbs().maxCoeff()));
        }
      }
      std::printf("plant (%s, %s): worst state difference %.3g, disturbance %.3g\n",
                  input == InputModel::Paper ? "paper" : "torque",
                  integrator == PlantIntegrator::Euler ? "euler" : "rk4", worst, worst_disturbance);
      EXPECT_LE(worst, 1e-12);
      EXPECT_LE(worst_disturbance, 1e-12);
    }
}

TEST(Batch, TheKernelsElementaryFunctionsEqualSleefsScalarAndSse2CodeBitForBit) {
  // The kernels' build (AVX here when the machine has it) against SLEEF's scalar purec and
  // SSE2 cinz functions: a trial's numbers must not depend on the instruction set.
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> angle(-40.0, 40.0), positive(1e-300, 10.0);
  int differing = 0;
  for (int n = 0; n < 250000; ++n) {
    Lanes x;
    for (int l = 0; l < 4; ++l) x[l] = n % 2 ? angle(random) : positive(random);
    const LaneElementary lanes = lane_elementary(x);
    for (int l = 0; l < 4; l += 2) {
      const __m128d pair = _mm_set_pd(x[l + 1], x[l]);
      double sse[5][2];
      _mm_storeu_pd(sse[0], Sleef_cinz_sind2_u10sse2(pair));
      _mm_storeu_pd(sse[1], Sleef_cinz_cosd2_u10sse2(pair));
      const Sleef___m128d_2 sc = Sleef_cinz_sincosd2_u10sse2(pair);
      _mm_storeu_pd(sse[2], sc.x);
      _mm_storeu_pd(sse[3], sc.y);
      _mm_storeu_pd(sse[4], Sleef_cinz_logd2_u10sse2(pair));
      for (int h = 0; h < 2; ++h) {
        const int lane = l + h;
        const Sleef_double_2 scalar_sc = Sleef_cinz_sincosd1_u10purec(x[lane]);
        const double scalar[5] = {Sleef_cinz_sind1_u10purec(x[lane]),
                                  Sleef_cinz_cosd1_u10purec(x[lane]), scalar_sc.x, scalar_sc.y,
                                  Sleef_cinz_logd1_u10purec(x[lane])};
        const double kernel[5] = {lanes.sin[lane], lanes.cos[lane], lanes.sincos_sin[lane],
                                  lanes.sincos_cos[lane], lanes.log[lane]};
        for (int f = 0; f < 5; ++f) {
          if (f == 4 && !(x[lane] > 0)) continue;
          differing += !same_bits(kernel[f], scalar[f]) || !same_bits(kernel[f], sse[f][h]);
        }
      }
    }
  }
  std::printf("elementary functions (%s kernels) against purec and SSE2: %d differ\n",
              lane_instruction_set(), differing);
  EXPECT_EQ(differing, 0);
}

TEST(Batch, BoxMullerInLanesEqualsTheScalarFormulaBitForBitAndLibmToRounding) {
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  double worst = 0;
  int differing = 0;
  for (int n = 0; n < 250000; ++n) {
    Lanes u1, u2, c, s;
    for (int l = 0; l < 4; ++l) {
      u1[l] = 1.0 - uniform(random);
      u2[l] = uniform(random);
    }
    if (n == 0) u1[0] = 1.0, u2[0] = 0.0;  // the ends of the ranges: r = 0, angle 0
    box_muller(u1, u2, c, s);
    for (int l = 0; l < 4; ++l) {
      double c1 = 0, s1 = 0;
      box_muller_one(u1[l], u2[l], c1, s1);
      differing += !same_bits(c[l], c1) || !same_bits(s[l], s1);
      const double r = std::sqrt(-2.0 * std::log(u1[l]));
      const double angle = 6.283185307179586476925286766559 * u2[l];
      worst = std::max(
          {worst, std::abs(c[l] - r * std::cos(angle)), std::abs(s[l] - r * std::sin(angle))});
    }
  }
  std::printf(
      "box_muller (%s) against the scalar cinz: %d of 10^6 pairs differ; against "
      "glibc %.3g\n",
      lane_instruction_set(), differing, worst);
  EXPECT_EQ(differing, 0);
  EXPECT_LE(worst, 1e-14);  // |z| < 6, SLEEF's 1-ulp functions
}

}  // namespace
}  // namespace hinfmc::sim
