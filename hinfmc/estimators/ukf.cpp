#include "hinfmc/estimators/ukf.hpp"

#include <cmath>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/toml_reader.hpp"

namespace hinfmc::study {

std::unique_ptr<EstimatorSettings> UkfSettings::clone() const {
  return std::make_unique<UkfSettings>(*this);
}

void UkfSettings::read(TomlReader& reader) {
  filter.read(reader, filter.noise, filter.q_shape);
  alpha = reader.number("alpha", alpha);
  beta = reader.number("beta", beta);
  kappa = reader.number("kappa", kappa);
  reader.reject_unknown_keys();
  reader.validated([&] { validate(); });
}

nlohmann::json UkfSettings::to_json() const {
  nlohmann::json j = filter.to_json();
  j["alpha"] = alpha;
  j["beta"] = beta;
  j["kappa"] = kappa;
  return j;
}

void UkfSettings::validate() const {
  filter.validate();
  require_setting(alpha > 0 && alpha <= 1, "alpha", alpha, "0 < alpha <= 1");
  require_setting(beta >= 0 && std::isfinite(beta), "beta", beta, "beta >= 0");
  require_setting(kappa > -sim::kStates && kappa <= 100, "kappa", kappa,
                  "-4 < kappa <= 100 (n + kappa > 0)");
}

Tuning UkfSettings::tuning() const {
  return filter.noise == NoiseModel::Tuned ? Tuning::Candidates : Tuning::None;
}

std::unique_ptr<EstimatorPlan> UkfSettings::resolve(const ScenarioNoise& noise) const {
  auto plan = std::make_unique<UkfPlan>();
  plan->options.filter = filter.resolve(noise);
  plan->q_shape = filter.q_shape;
  plan->options.alpha = alpha;
  plan->options.beta = beta;
  plan->options.kappa = kappa;
  return plan;
}

std::unique_ptr<EstimatorPlan> UkfPlan::clone() const {
  return std::make_unique<UkfPlan>(*this);
}

std::unique_ptr<sim::BatchEstimator> UkfPlan::make_batch(const EstimatorCase& c) const {
  return sim::make_batch_ukf(c.model, c.C, c.dt, options);
}

std::unique_ptr<sim::Estimator> UkfPlan::make_reference(const EstimatorCase& c) const {
  return std::make_unique<sim::UnscentedKalmanFilter>(c.model, c.C, c.dt, options);
}

std::vector<TuningCandidate> UkfPlan::candidates(const CalibrationSettings& settings) const {
  std::vector<TuningCandidate> out;
  for (NoiseCandidate& n : noise_candidates(options.filter.noise, q_shape, settings)) {
    auto tried = std::make_unique<UkfPlan>(*this);
    tried->options.filter.noise = n.noise;
    out.push_back({std::move(n.settings), std::move(tried)});
  }
  return out;
}

std::vector<TuningAxis> UkfPlan::tuning_axes(const CalibrationSettings& settings) const {
  return noise_axes(q_shape, settings);
}

std::unique_ptr<EstimatorPlan> UkfPlan::candidate_at(const nlohmann::json& point) const {
  auto tried = std::make_unique<UkfPlan>(*this);
  tried->options.filter.noise = noise_at(options.filter.noise, q_shape, point);
  return tried;
}

EstimatorDescriptor ukf_descriptor() {
  return {vocabulary::EstimatorId::Ukf, "ukf",
          [] { return std::unique_ptr<EstimatorSettings>(std::make_unique<UkfSettings>()); }};
}

}  // namespace hinfmc::study
