#include "hinfmc/estimators/kalman_noise.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/toml_reader.hpp"

namespace hinfmc::study {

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

void FilterSettings::read(TomlReader& reader, NoiseModel default_noise) {
  noise = read_choice(reader, "noise", kNoiseModelNames, default_noise);
  prediction = read_choice(reader, "prediction", kPredictionNames, prediction);
  q = reader.number("q", q);
  r = reader.number("r", r);
  p0 = reader.number("p0", p0);
  wrap_angles = reader.boolean("wrap_angles", wrap_angles);
}

nlohmann::json FilterSettings::to_json() const {
  return {{"noise", kNoiseModelNames.name(noise)},
          {"prediction", kPredictionNames.name(prediction)},
          {"q", q},
          {"r", r},
          {"p0", p0},
          {"wrap_angles", wrap_angles}};
}

void FilterSettings::validate() const {
  require_setting(q > 0 && std::isfinite(q), "q", q, "a variance rate > 0");
  require_setting(r > 0 && std::isfinite(r), "r", r, "a variance > 0");
  require_setting(p0 > 0 && std::isfinite(p0), "p0", p0, "an initial variance > 0");
}

sim::DiscreteFilterOptions FilterSettings::resolve(const ScenarioNoise& scenario) const {
  sim::DiscreteFilterOptions options;
  options.noise = resolve_noise(*this, scenario, std::numeric_limits<double>::quiet_NaN());
  options.prediction = resolve_prediction(prediction, scenario);
  options.p0 = p0;
  options.wrap_angles = wrap_angles;
  return options;
}

sim::KalmanNoise resolve_noise(const FilterSettings& settings, const ScenarioNoise& scenario,
                               double tuned_q_d) {
  const double matched_r = scenario.measurement_noise * scenario.measurement_noise;
  switch (settings.noise) {
    case NoiseModel::Matched: {
      if (resolve_prediction(settings.prediction, scenario) != sim::Prediction::Euler) {
        sim::KalmanNoise held{0, sim::StateMatrix::Identity(), matched_r};
        held.held_variance = scenario.process_noise * scenario.process_noise;
        return held;
      }
      const double step = scenario.dt * scenario.process_noise;
      return {step * step, noise_shape(scenario.entry, scenario.dt), matched_r};
    }
    case NoiseModel::Paper:
      return {scenario.dt * settings.q, sim::StateMatrix::Identity(), settings.r};
    case NoiseModel::Tuned:
      // The tuned scale on the structure of how the plant takes disturbances: where they
      // enter as accelerations (multibody, torque input) so does the model error the tuned
      // Q must absorb (a payload changes the acceleration rows of A only).
      return {tuned_q_d, noise_shape(scenario.entry, scenario.dt), matched_r};
  }
  return {};
}

std::vector<NoiseCandidate> noise_candidates(const sim::KalmanNoise& resolved,
                                             const CalibrationSettings& calibration,
                                             bool vary_shape) {
  std::vector<std::pair<std::string, sim::StateMatrix>> shapes{
      {"identity", sim::StateMatrix::Identity()}};
  if (vary_shape && !resolved.shape.isIdentity(0.0))
    shapes.insert(shapes.begin(), {"accelerations", resolved.shape});
  const std::vector<double> grid = calibration.q_grid();
  std::vector<NoiseCandidate> candidates;
  for (const auto& [shape_name, shape] : shapes)
    for (double q_d : grid) {
      NoiseCandidate c{{{"q_d", q_d}}, resolved};
      if (shapes.size() > 1) c.settings["shape"] = shape_name;
      c.noise.q_d = q_d;
      c.noise.shape = shape;
      candidates.push_back(std::move(c));
    }
  return candidates;
}

std::vector<TuningAxis> noise_axes(const CalibrationSettings& calibration) {
  return {{"q_d", calibration.q_grid(), kMinTunedQ, kMaxTunedQ, TuningAxis::Step::Log}};
}

sim::KalmanNoise noise_at(const sim::KalmanNoise& resolved, const nlohmann::json& point) {
  sim::KalmanNoise noise = resolved;
  noise.q_d = point.at("q_d").get<double>();
  noise.shape = point.value("shape", std::string("identity")) == "accelerations"
                    ? resolved.shape
                    : sim::StateMatrix::Identity();
  return noise;
}

}  // namespace hinfmc::study
