#include "hinfmc/estimators/ekf.hpp"

#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/toml_reader.hpp"

namespace hinfmc::study {

std::unique_ptr<EstimatorSettings> EkfSettings::clone() const {
  return std::make_unique<EkfSettings>(*this);
}

void EkfSettings::read(TomlReader& reader) {
  variant = read_choice(reader, "variant", kEkfVariantNames, variant);
  // The paper's variant takes Q = q I: its defaults are the paper's noise, a scalar if tuned.
  const bool paper = variant == EkfVariant::Paper;
  filter.read(reader, paper ? NoiseModel::Paper : filter.noise,
              paper ? QShape::Scalar : filter.q_shape);
  p_max = reader.number("p_max", p_max);
  clip = reader.number("clip", clip);
  reader.reject_unknown_keys();
  reader.validated([&] { validate(); });
}

nlohmann::json EkfSettings::to_json() const {
  nlohmann::json j = filter.to_json();
  j["variant"] = kEkfVariantNames.name(variant);
  j["p_max"] = p_max;
  j["clip"] = clip;
  return j;
}

void EkfSettings::validate() const {
  filter.validate();
  if (variant == EkfVariant::Paper && filter.prediction != PredictionChoice::Euler &&
      filter.prediction != PredictionChoice::Plant)
    throw InvalidSetting("prediction", kPredictionNames.name(filter.prediction),
                         "\"euler\" with variant = \"paper\" (section 3.5 predicts by Euler)");
  if (variant == EkfVariant::Paper && filter.noise == NoiseModel::Tuned &&
      filter.q_shape != QShape::Scalar)
    throw InvalidSetting("q_shape", kQShapeNames.name(filter.q_shape),
                         "\"scalar\" with variant = \"paper\" (its Q is q I)");
  require_setting(p_max > 0, "p_max", p_max, "a covariance bound > 0");
  require_setting(clip > 0, "clip", clip, "a bound > 0");
}

Tuning EkfSettings::tuning() const {
  return filter.noise == NoiseModel::Tuned ? Tuning::Candidates : Tuning::None;
}

std::unique_ptr<EstimatorPlan> EkfSettings::resolve(const ScenarioNoise& noise) const {
  auto plan = std::make_unique<EkfPlan>();
  plan->variant = variant;
  plan->dt = noise.dt;
  // §3.5 predicts by Euler: so does the paper variant's noise, whatever "plant" means here.
  FilterSettings resolved = filter;
  if (variant == EkfVariant::Paper) resolved.prediction = PredictionChoice::Euler;
  plan->options = resolved.resolve(noise);
  plan->q_shape = filter.q_shape;
  plan->paper.p0 = filter.p0;
  plan->paper.p_max = p_max;
  plan->paper.clip = clip;
  plan->set_noise(plan->options.noise);
  return plan;
}

std::unique_ptr<EstimatorPlan> EkfPlan::clone() const {
  return std::make_unique<EkfPlan>(*this);
}

void EkfPlan::set_noise(const sim::KalmanNoise& noise) {
  options.noise = noise;
  paper.q = noise.q_d / dt;
  paper.r = noise.r;
}

std::unique_ptr<sim::BatchEstimator> EkfPlan::make_batch(const EstimatorCase& c) const {
  if (variant == EkfVariant::Paper) return sim::make_batch_paper_ekf(c.model, c.C, c.dt, paper);
  return sim::make_batch_discrete_ekf(c.model, c.C, c.dt, options);
}

std::unique_ptr<sim::Estimator> EkfPlan::make_reference(const EstimatorCase& c) const {
  if (variant == EkfVariant::Paper)
    return std::make_unique<sim::PaperExtendedKalmanFilter>(c.model, c.C, c.dt, paper);
  return std::make_unique<sim::DiscreteExtendedKalmanFilter>(c.model, c.C, c.dt, options);
}

std::vector<TuningCandidate> EkfPlan::candidates(const CalibrationSettings& settings) const {
  std::vector<TuningCandidate> out;
  for (NoiseCandidate& n : noise_candidates(options.noise, q_shape, settings)) {
    auto tried = std::make_unique<EkfPlan>(*this);
    tried->set_noise(n.noise);
    out.push_back({std::move(n.settings), std::move(tried)});
  }
  return out;
}

std::vector<TuningAxis> EkfPlan::tuning_axes(const CalibrationSettings& settings) const {
  return noise_axes(q_shape, settings);
}

std::unique_ptr<EstimatorPlan> EkfPlan::candidate_at(const nlohmann::json& point) const {
  auto tried = std::make_unique<EkfPlan>(*this);
  tried->set_noise(noise_at(options.noise, q_shape, point));
  return tried;
}

EstimatorDescriptor ekf_descriptor() {
  return {vocabulary::EstimatorId::Ekf, "ekf",
          [] { return std::unique_ptr<EstimatorSettings>(std::make_unique<EkfSettings>()); }};
}

}  // namespace hinfmc::study
