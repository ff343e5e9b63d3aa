#include "hinfmc/config/estimator_settings.hpp"

#include <cmath>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/config/scenario.hpp"

namespace hinfmc::study {

namespace {

constexpr double kMinTunedQ = 1e-30;
constexpr double kMaxTunedQ = 1e10;

void require(bool holds, const std::string& key, double value, const std::string& expected) {
  if (!holds) throw InvalidSetting(key, setting_text(value), expected);
}

void require_grid(const std::vector<double>& grid, const std::string& key, double low, double high,
                  const std::string& expected) {
  if (grid.empty()) throw InvalidSetting(key, "[]", "a non-empty list of " + expected);
  for (double value : grid) require(value >= low && value <= high, key, value, expected);
}

}  // namespace

void FilterSettings::validate() const {
  require(q > 0 && std::isfinite(q), "q", q, "a variance rate > 0");
  require(r > 0 && std::isfinite(r), "r", r, "a variance > 0");
  require(p0 > 0 && std::isfinite(p0), "p0", p0, "an initial variance > 0");
}

void EkfSettings::validate() const {
  filter.validate();
  require(p_max > 0, "p_max", p_max, "a covariance bound > 0");
  require(clip > 0, "clip", clip, "a bound > 0");
}

void UkfSettings::validate() const {
  filter.validate();
  require(alpha > 0 && alpha <= 1, "alpha", alpha, "0 < alpha <= 1");
  require(beta >= 0 && std::isfinite(beta), "beta", beta, "beta >= 0");
  require(kappa > -sim::kStates && kappa <= 100, "kappa", kappa,
          "-4 < kappa <= 100 (n + kappa > 0)");
}

void HinfSettings::validate() const {
  require_grid(disk_radii, "disk_radii", 1e-3, 0.999, "radii r*dt in (0, 1)");
  require_grid(alphas, "alphas", 0, 1e3, "decay rates in [0, 1000] 1/s");
  require_grid(noise_weights, "noise_weights", 1e-6, 1e6, "weights in [1e-6, 1e6]");
}

std::vector<double> CalibrationSettings::q_grid() const {
  std::vector<double> grid;
  for (int i = 0; i < q_points; ++i)
    grid.push_back(q_points == 1 ? q_min
                                 : q_min * std::pow(q_max / q_min, double(i) / (q_points - 1)));
  return grid;
}

void CalibrationSettings::validate() const {
  if (trials < 1 || trials > 10000)
    throw InvalidSetting("trials", std::to_string(trials), "1 <= trials <= 10000");
  require(from >= 0 && std::isfinite(from), "from", from, "a time >= 0 s");
  // q_d is a per-sample state variance: below 1e-30 it is nothing next to the rounding of a
  // covariance of order 1, above 1e10 a state no divergence threshold lets live; in between
  // the log grid q_min (q_max/q_min)^(i/(n-1)) stays finite.
  require(q_min >= kMinTunedQ && q_min <= kMaxTunedQ, "q_min", q_min,
          "a variance within [1e-30, 1e10] (the log-spaced grid must stay finite)");
  require(q_max >= q_min && q_max <= kMaxTunedQ, "q_max", q_max,
          "q_min <= q_max <= 1e10 (the log-spaced grid must stay finite)");
  if (q_points < 1 || q_points > 200)
    throw InvalidSetting("q_points", std::to_string(q_points), "1 <= q_points <= 200");
}

namespace {

/// Q_d / q_d for noise entering as `entry` says: I, or per joint (θ, θ̇) the covariance of
/// Δθ = Δt²ω/2, Δθ̇ = Δt ω in units of the rate's (Δt ω)².
sim::StateMatrix noise_shape(ProcessNoiseEntry entry, double dt) {
  sim::StateMatrix shape = sim::StateMatrix::Identity();
  if (entry == ProcessNoiseEntry::Accelerations) {
    shape.setZero();
    for (int angle : {0, 2}) {
      shape(angle, angle) = dt * dt / 4;
      shape(angle, angle + 1) = shape(angle + 1, angle) = dt / 2;
      shape(angle + 1, angle + 1) = 1;
    }
  }
  return shape;
}

}  // namespace

sim::KalmanNoise resolve_noise(const FilterSettings& settings, const Scenario& scenario,
                               ProcessNoiseEntry entry, double tuned_q_d) {
  const double matched_r = scenario.measurement_noise * scenario.measurement_noise;
  switch (settings.noise) {
    case NoiseModel::Matched: {
      const double step = scenario.dt * scenario.process_noise;
      return {step * step, noise_shape(entry, scenario.dt), matched_r};
    }
    case NoiseModel::Paper:
      return {scenario.dt * settings.q, sim::StateMatrix::Identity(), settings.r};
    case NoiseModel::Tuned:
      // The tuned scale on the structure of how the plant takes disturbances: where they
      // enter as accelerations (multibody, torque input) so does the model error the tuned
      // Q must absorb (a payload changes the acceleration rows of A only).
      return {tuned_q_d, noise_shape(entry, scenario.dt), matched_r};
  }
  return {};
}

}  // namespace hinfmc::study
