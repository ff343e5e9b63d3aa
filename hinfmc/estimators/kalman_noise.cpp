#include "hinfmc/estimators/kalman_noise.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/toml_reader.hpp"

namespace hinfmc::study {

namespace {

/// Per joint (θ, θ̇) the covariance of Δθ = Δt²ω/2, Δθ̇ = Δt ω in units of the rate's
/// (Δt ω)²: what an acceleration held over the step adds.
sim::StateMatrix acceleration_shape(double dt) {
  sim::StateMatrix shape = sim::StateMatrix::Zero();
  for (int angle : {0, 2}) {
    shape(angle, angle) = dt * dt / 4;
    shape(angle, angle + 1) = shape(angle + 1, angle) = dt / 2;
    shape(angle + 1, angle + 1) = 1;
  }
  return shape;
}

/// Q_d / q_d for noise entering as `entry` says.
sim::StateMatrix noise_shape(ProcessNoiseEntry entry, double dt) {
  return entry == ProcessNoiseEntry::Accelerations ? acceleration_shape(dt)
                                                   : sim::StateMatrix::Identity();
}

}  // namespace

void FilterSettings::read(TomlReader& reader, NoiseModel default_noise, QShape default_shape) {
  noise = read_choice(reader, "noise", kNoiseModelNames, default_noise);
  prediction = read_choice(reader, "prediction", kPredictionNames, prediction);
  q_shape = read_choice(reader, "q_shape", kQShapeNames, default_shape);
  q = reader.number("q", q);
  r = reader.number("r", r);
  p0 = reader.number("p0", p0);
  wrap_angles = reader.boolean("wrap_angles", wrap_angles);
}

nlohmann::json FilterSettings::to_json() const {
  return {{"noise", kNoiseModelNames.name(noise)},
          {"prediction", kPredictionNames.name(prediction)},
          {"q_shape", kQShapeNames.name(q_shape)},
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
  options.noise = resolve_noise(*this, scenario);
  options.prediction = resolve_prediction(prediction, scenario);
  options.p0 = p0;
  options.wrap_angles = wrap_angles;
  return options;
}

sim::KalmanNoise resolve_noise(const FilterSettings& settings, const ScenarioNoise& scenario) {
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
    case NoiseModel::Tuned: {
      // A payload changes the acceleration rows of A only, so the model error the tuned Q
      // absorbs enters as an acceleration: the "acceleration" shape says so for any plant.
      const sim::StateMatrix shape = settings.q_shape == QShape::Acceleration
                                         ? acceleration_shape(scenario.dt)
                                         : sim::StateMatrix::Identity();
      return {std::numeric_limits<double>::quiet_NaN(), shape, matched_r};
    }
  }
  return {};
}

std::vector<NoiseCandidate> noise_candidates(const sim::KalmanNoise& resolved, QShape shape,
                                             const CalibrationSettings& calibration) {
  std::vector<NoiseCandidate> candidates;
  for (double q_d : calibration.q_grid()) {
    nlohmann::json point;
    if (shape == QShape::Diagonal)
      for (const char* key : kDiagonalQKeys) point[key] = q_d;
    else
      point["q_d"] = q_d;
    candidates.push_back({point, noise_at(resolved, shape, point)});
  }
  return candidates;
}

std::vector<TuningAxis> noise_axes(QShape shape, const CalibrationSettings& calibration) {
  std::vector<TuningAxis> axes;
  if (shape != QShape::Diagonal)
    return {{"q_d", calibration.q_grid(), kMinTunedQ, kMaxTunedQ, TuningAxis::Step::Log}};
  for (const char* key : kDiagonalQKeys)
    axes.push_back({key, calibration.q_grid(), kMinTunedQ, kMaxTunedQ, TuningAxis::Step::Log});
  return axes;
}

sim::KalmanNoise noise_at(const sim::KalmanNoise& resolved, QShape shape,
                          const nlohmann::json& point) {
  sim::KalmanNoise noise = resolved;
  if (shape != QShape::Diagonal) {
    noise.q_d = point.at("q_d").get<double>();
    return noise;
  }
  noise.q_d = 1;
  noise.shape.setZero();
  for (int j = 0; j < sim::kStates; ++j)
    noise.shape(j, j) = point.at(kDiagonalQKeys[static_cast<std::size_t>(j)]).get<double>();
  return noise;
}

}  // namespace hinfmc::study
