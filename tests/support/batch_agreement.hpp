#pragma once
// A batch kernel against its single-trial reference class (sim/batch.hpp, sim/estimators.hpp):
// four lanes with their own prior, measurements and ρ, stepped by both, and the kernel's
// lane independence. Used by tests/sim/ for each kernel and by tests/estimators/ for every
// registered estimator's plan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "hinfmc/sim/batch.hpp"
#include "hinfmc/sim/estimators.hpp"

namespace hinfmc::testing {

using namespace hinfmc::sim;

inline NlpvModel test_model(InputModel input = InputModel::Paper) {
  NlpvModel m;
  m.A1 << 0, 1, 0, 0, -25, -0.7, 27, 0.9, 0, 0, 0, 1, 34, 1.8, -100, -3;
  m.A2 << 0, 1, 0, 0, -22, -0.4, 0, 0.4, 0, 0, 0, 1, 46, 0.9, 0, -1.5;
  m.input = input;
  m.B = driven_input_rows(input, InputMatrix::Identity(4, 4));
  m.phi_gain = 0.5;
  return m;
}

inline OutputMatrix full() {
  return OutputMatrix::Identity(4, 4);
}
inline OutputMatrix angles() {
  OutputMatrix C = OutputMatrix::Zero(2, 4);
  C(0, 0) = C(1, 2) = 1;
  return C;
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/// The estimates of four lanes with their own prior, measurements and ρ, each stepped by
/// the batch kernel and by its reference: the worst relative difference over `steps` steps,
/// and whether the kernel's lanes equal a run with the lanes in reverse order bit for bit.
struct Agreement {
  double worst = 0;
  bool lanes_independent = true;
  int non_finite = 0;  ///< compared values that were not finite (in both)
};

inline Agreement compare(const std::function<std::unique_ptr<BatchEstimator>()>& make_batch,
                         const std::function<std::unique_ptr<Estimator>()>& make_reference,
                         const OutputMatrix& C, int steps, double amplitude = 0.8) {
  const Eigen::Index p = C.rows();
  std::mt19937_64 random(17);
  std::normal_distribution<double> noise(0.0, 0.01);
  // Lane l's truth: a slow sinusoid per state with its own phase; its prior is off by l/4.
  auto truth = [amplitude](int lane, int k) {
    State x;
    for (int j = 0; j < 4; ++j) x[j] = amplitude * std::sin(0.02 * k + 0.7 * lane + j);
    return x;
  };
  std::vector<std::vector<Output>> y(4, std::vector<Output>(static_cast<std::size_t>(steps) + 1));
  for (int l = 0; l < 4; ++l)
    for (int k = 0; k <= steps; ++k) {
      Output v(p);
      for (Eigen::Index i = 0; i < p; ++i) v[i] = noise(random);
      y[static_cast<std::size_t>(l)][static_cast<std::size_t>(k)] = C * truth(l, k) + v;
    }
  // ρ over step k: at its start, middle and end (what a predictor with stage times uses).
  auto rho_at = [](int lane, double k) { return 0.5 + 0.5 * std::sin(0.01 * k + lane); };
  auto rho_of = [&](int lane, int k) {
    return IntervalSchedule(rho_at(lane, k), rho_at(lane, k + 0.5), rho_at(lane, k + 1));
  };
  const Input u = Input::Constant(4, 0.3);

  // forward: lane l runs trial l; reversed: lane l runs trial 3 − l.
  auto batch_of = [&](bool reversed, std::vector<BatchState>& estimates) {
    std::unique_ptr<BatchEstimator> batch = make_batch();
    auto trial = [&](int lane) { return reversed ? 3 - lane : lane; };
    auto outputs = [&](int k) {
      BatchOutput out{};
      for (int l = 0; l < 4; ++l)
        for (Eigen::Index i = 0; i < p; ++i)
          out[static_cast<std::size_t>(i)][l] =
              y[static_cast<std::size_t>(trial(l))][static_cast<std::size_t>(k)][i];
      return out;
    };
    BatchState x0{};
    for (int l = 0; l < 4; ++l)
      set_lane(x0, l, truth(trial(l), 0) + State::Constant(0.25 * trial(l)));
    batch->reset(x0, outputs(0));
    estimates.push_back(batch->estimate());
    for (int k = 0; k < steps; ++k) {
      Lanes start, middle, end;
      for (int l = 0; l < 4; ++l) {
        const IntervalSchedule rho = rho_of(trial(l), k);
        start[l] = rho.start;
        middle[l] = rho.middle;
        end[l] = rho.end;
      }
      batch->step(LaneSchedule(start, middle, end), u, outputs(k + 1));
      estimates.push_back(batch->estimate());
    }
  };
  std::vector<BatchState> forward, reversed;
  batch_of(false, forward);
  batch_of(true, reversed);

  Agreement agreement;
  for (int l = 0; l < 4; ++l) {
    std::unique_ptr<Estimator> reference = make_reference();
    const auto& y_l = y[static_cast<std::size_t>(l)];
    reference->reset(truth(l, 0) + State::Constant(0.25 * l), y_l[0]);
    for (int k = 0; k <= steps; ++k) {
      if (k > 0) reference->step(rho_of(l, k - 1), u, y_l[static_cast<std::size_t>(k)]);
      const State batch = lane_state(forward[static_cast<std::size_t>(k)], l);
      const State mirrored = lane_state(reversed[static_cast<std::size_t>(k)], 3 - l);
      for (int j = 0; j < 4; ++j) {
        agreement.lanes_independent =
            agreement.lanes_independent && same_bits(batch[j], mirrored[j]);
        const double expected = reference->estimate()[j];
        if (!std::isfinite(expected) || !std::isfinite(batch[j])) {
          // Non-finite only together (then the same kind), and counted: a run that turns NaN
          // compares nothing after.
          ++agreement.non_finite;
          if (std::isnan(expected) != std::isnan(batch[j]) ||
              (!std::isnan(expected) && expected != batch[j]))
            agreement.worst = std::numeric_limits<double>::infinity();
          continue;
        }
        const double scale = std::max(1.0, std::abs(expected));
        agreement.worst = std::max(agreement.worst, std::abs(batch[j] - expected) / scale);
      }
    }
  }
  return agreement;
}

inline GainMatrix gains(const OutputMatrix& C, double scale) {
  GainMatrix L = scale * C.transpose();
  return L;
}

inline void expect_agreement(const char* name, const Agreement& a, double tolerance) {
  std::printf(
      "%s: worst difference from the reference %.3g, lanes independent %d, %d values "
      "not finite\n",
      name, a.worst, a.lanes_independent, a.non_finite);
  EXPECT_LE(a.worst, tolerance) << name;
  EXPECT_EQ(a.non_finite, 0) << name;
  EXPECT_TRUE(a.lanes_independent) << name;
}

}  // namespace hinfmc::testing
