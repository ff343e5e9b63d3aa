#include "hinfmc/estimators/hinf_observer.hpp"

#include <algorithm>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/toml_reader.hpp"

namespace hinfmc::study {

namespace {

void require_grid(const std::vector<double>& grid, const std::string& key, double low, double high,
                  const std::string& expected) {
  if (grid.empty()) throw InvalidSetting(key, "[]", "a non-empty list of " + expected);
  for (double value : grid) require_setting(value >= low && value <= high, key, value, expected);
}

}  // namespace

std::unique_ptr<EstimatorSettings> HinfSettings::clone() const {
  return std::make_unique<HinfSettings>(*this);
}

void HinfSettings::read(TomlReader& reader) {
  tuning_mode = read_choice(reader, "tuning", kHinfTuningNames, tuning_mode);
  prediction = read_choice(reader, "prediction", kPredictionNames, prediction);
  for (auto [key, grid] : {std::pair{"disk_radii", &disk_radii}, std::pair{"alphas", &alphas},
                           std::pair{"noise_weights", &noise_weights}})
    if (reader.has(key)) *grid = reader.numbers(key);
  reader.reject_unknown_keys();
  reader.validated([&] { validate(); });
}

nlohmann::json HinfSettings::to_json() const {
  return {{"tuning", kHinfTuningNames.name(tuning_mode)},
          {"prediction", kPredictionNames.name(prediction)},
          {"disk_radii", disk_radii},
          {"alphas", alphas},
          {"noise_weights", noise_weights}};
}

void HinfSettings::validate() const {
  require_grid(disk_radii, "disk_radii", 1e-3, 0.999, "radii r*dt in (0, 1)");
  require_grid(alphas, "alphas", 0, 1e3, "decay rates in [0, 1000] 1/s");
  require_grid(noise_weights, "noise_weights", 1e-6, 1e6, "weights in [1e-6, 1e6]");
}

std::vector<TuningAxis> HinfSettings::tuning_axes() const {
  const auto ascending = [](std::vector<double> values) {
    std::sort(values.begin(), values.end());
    return values;
  };
  return {{"disk_radius", ascending(disk_radii), 1e-3, 0.999, TuningAxis::Step::LogDistanceToOne},
          {"alpha", ascending(alphas), 0, 1e3, TuningAxis::Step::Log},
          {"noise_weight", ascending(noise_weights), 1e-6, 1e6, TuningAxis::Step::Log}};
}

Tuning HinfSettings::tuning() const {
  return tuning_mode == HinfTuning::Calibrated ? Tuning::Design : Tuning::None;
}

std::unique_ptr<EstimatorPlan> HinfSettings::resolve(const ScenarioNoise& noise) const {
  auto plan = std::make_unique<HinfPlan>();
  plan->prediction = resolve_prediction(prediction, noise);
  return plan;
}

std::unique_ptr<EstimatorPlan> HinfPlan::clone() const {
  return std::make_unique<HinfPlan>(*this);
}

std::unique_ptr<sim::BatchEstimator> HinfPlan::make_batch(const EstimatorCase& c) const {
  return sim::make_batch_hinf(c.model, c.C, c.L1, c.L2, c.dt, prediction);
}

std::unique_ptr<sim::Estimator> HinfPlan::make_reference(const EstimatorCase& c) const {
  return std::make_unique<sim::HinfObserver>(c.model, c.C, c.L1, c.L2, c.dt, prediction);
}

EstimatorDescriptor hinf_observer_descriptor() {
  return {vocabulary::EstimatorId::Hinf, "hinf",
          [] { return std::unique_ptr<EstimatorSettings>(std::make_unique<HinfSettings>()); }};
}

}  // namespace hinfmc::study
