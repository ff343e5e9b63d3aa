#include "hinfmc/estimators/adaptive_ekf.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/toml_reader.hpp"

namespace hinfmc::study {

std::unique_ptr<EstimatorSettings> AdaptiveEkfSettings::clone() const {
  return std::make_unique<AdaptiveEkfSettings>(*this);
}

void AdaptiveEkfSettings::read(TomlReader& reader) {
  filter.read(reader, filter.noise, filter.q_shape);
  if (reader.is_string("window")) {
    if (reader.string("window", "") != "tuned")
      reader.fail("window", "expected a window of innovations in steps or \"tuned\"");
    window_tuned = true;
  } else if (reader.has("window")) {
    const long long steps = reader.integer("window", window);
    if (steps < kMinAdaptiveWindow || steps > kMaxAdaptiveWindow)
      reader.fail("window", "expected 2 <= window <= 100000 (innovations, in steps)");
    window = static_cast<int>(steps);
    window_tuned = false;
  }
  reader.reject_unknown_keys();
  reader.validated([&] { validate(); });
}

nlohmann::json AdaptiveEkfSettings::to_json() const {
  nlohmann::json j = filter.to_json();
  j["window"] = window_tuned ? nlohmann::json("tuned") : nlohmann::json(window);
  return j;
}

void AdaptiveEkfSettings::validate() const {
  filter.validate();
  if (filter.noise == NoiseModel::Tuned)
    throw InvalidSetting("noise", "tuned",
                         "\"matched\" or \"paper\" (the adaptive EKF estimates its Q from its "
                         "innovations; tune its window instead)");
  require_setting(window >= kMinAdaptiveWindow && window <= kMaxAdaptiveWindow, "window",
                  static_cast<double>(window), "2 <= window <= 100000");
}

std::unique_ptr<EstimatorPlan> AdaptiveEkfSettings::resolve(const ScenarioNoise& noise) const {
  auto plan = std::make_unique<AdaptiveEkfPlan>();
  plan->options.filter = filter.resolve(noise);
  plan->options.window = window;
  plan->longest_window =
      std::max(kMinAdaptiveWindow, std::min(kMaxAdaptiveWindow, noise.steps / 2));
  if (window_tuned)
    for (double w : window_grid)
      if (w <= plan->longest_window) plan->window_grid.push_back(w);
  if (window_tuned && plan->window_grid.empty()) plan->window_grid.push_back(plan->longest_window);
  return plan;
}

std::unique_ptr<EstimatorPlan> AdaptiveEkfPlan::clone() const {
  return std::make_unique<AdaptiveEkfPlan>(*this);
}

std::unique_ptr<sim::BatchEstimator> AdaptiveEkfPlan::make_batch(const EstimatorCase& c) const {
  return sim::make_batch_adaptive_ekf(c.model, c.C, c.dt, options);
}

std::unique_ptr<sim::Estimator> AdaptiveEkfPlan::make_reference(const EstimatorCase& c) const {
  return std::make_unique<sim::AdaptiveExtendedKalmanFilter>(c.model, c.C, c.dt, options);
}

std::vector<TuningCandidate> AdaptiveEkfPlan::candidates(
    const CalibrationSettings& /*settings*/) const {
  std::vector<TuningCandidate> out;
  for (double window : window_grid)
    out.push_back({{{"window", window}}, candidate_at({{"window", window}})});
  return out;
}

std::vector<TuningAxis> AdaptiveEkfPlan::tuning_axes(
    const CalibrationSettings& /*settings*/) const {
  if (window_grid.empty()) return {};
  TuningAxis axis;
  axis.name = "window";
  axis.values = window_grid;
  axis.lowest = kMinAdaptiveWindow;
  axis.highest = longest_window;
  axis.step = TuningAxis::Step::Log;
  return {axis};
}

std::unique_ptr<EstimatorPlan> AdaptiveEkfPlan::candidate_at(const nlohmann::json& point) const {
  auto tried = std::make_unique<AdaptiveEkfPlan>(*this);
  tried->options.window = static_cast<int>(std::lround(point.at("window").get<double>()));
  return tried;
}

EstimatorDescriptor adaptive_ekf_descriptor() {
  return {vocabulary::EstimatorId::AdaptiveEkf, "aekf", [] {
            return std::unique_ptr<EstimatorSettings>(std::make_unique<AdaptiveEkfSettings>());
          }};
}

}  // namespace hinfmc::study
