#include "hinfmc/estimators/imm.hpp"

#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/toml_reader.hpp"

namespace hinfmc::study {

std::unique_ptr<EstimatorSettings> ImmSettings::clone() const {
  return std::make_unique<ImmSettings>(*this);
}

void ImmSettings::read(TomlReader& reader) {
  filter.read(reader, filter.noise, filter.q_shape);
  if (reader.is_string("payloads")) {
    if (reader.string("payloads", "") != "range")
      reader.fail("payloads", "expected a list of payload hypotheses in kg or \"range\"");
    payloads.clear();
  } else if (reader.has("payloads")) {
    payloads = reader.numbers("payloads");
    if (payloads.empty()) reader.fail("payloads", "expected 1 to 16 payload hypotheses in kg");
    if (reader.has("modes"))
      reader.fail("modes", "expected no modes with declared payloads (M is their count)");
  }
  const long long m = reader.integer("modes", modes);
  if (m < 1 || m > kMaxImmModes) reader.fail("modes", "expected 1 <= modes <= 16");
  modes = static_cast<int>(m);
  stay = reader.number("stay", stay);
  reader.reject_unknown_keys();
  reader.validated([&] { validate(); });
}

nlohmann::json ImmSettings::to_json() const {
  nlohmann::json j = filter.to_json();
  j["payloads"] = payloads.empty() ? nlohmann::json("range") : nlohmann::json(payloads);
  j["modes"] = modes;
  j["stay"] = stay;
  return j;
}

void ImmSettings::validate() const {
  filter.validate();
  if (payloads.size() > static_cast<std::size_t>(kMaxImmModes))
    throw InvalidSetting("payloads", std::to_string(payloads.size()) + " hypotheses",
                         "1 to 16 payload hypotheses");
  for (double p : payloads)
    require_setting(p >= 0 && p <= 100, "payloads", p, "payloads within [0, 100] kg");
  require_setting(modes >= 1 && modes <= kMaxImmModes, "modes", static_cast<double>(modes),
                  "1 <= modes <= 16");
  require_setting(stay > 0 && stay <= 1, "stay", stay,
                  "a probability 0 < stay <= 1 of staying in a mode");
  // Mixing and the output average the modes' states linearly: wrapped angles near ±π would
  // average to 0.
  if (filter.wrap_angles)
    throw InvalidSetting("wrap_angles", "true", "false (the IMM mixes its modes' angles linearly)");
}

Tuning ImmSettings::tuning() const {
  return filter.noise == NoiseModel::Tuned ? Tuning::Candidates : Tuning::None;
}

std::unique_ptr<EstimatorPlan> ImmSettings::resolve(const ScenarioNoise& noise) const {
  auto plan = std::make_unique<ImmPlan>();
  plan->filter = filter.resolve(noise);
  plan->q_shape = filter.q_shape;
  plan->payloads = payloads;
  plan->modes = modes;
  plan->stay = stay;
  return plan;
}

std::vector<double> ImmPlan::hypotheses(const EstimatorCase& c) const {
  if (!payloads.empty()) return payloads;
  std::vector<double> out;
  for (int i = 0; i < modes; ++i)
    out.push_back(modes == 1 ? c.payload_lo
                             : c.payload_lo + (c.payload_hi - c.payload_lo) * i / (modes - 1));
  return out;
}

sim::ImmOptions ImmPlan::options(const EstimatorCase& c) const {
  sim::ImmOptions o;
  o.filter = filter;
  for (double payload : hypotheses(c))
    o.models.push_back(c.model_at_payload ? c.model_at_payload(payload) : c.model);
  const auto m = static_cast<Eigen::Index>(o.models.size());
  o.transition = Eigen::MatrixXd::Constant(m, m, m == 1 ? 1.0 : (1.0 - stay) / (m - 1));
  o.transition.diagonal().setConstant(m == 1 ? 1.0 : stay);
  o.initial = Eigen::VectorXd::Constant(m, 1.0 / m);
  return o;
}

std::unique_ptr<EstimatorPlan> ImmPlan::clone() const {
  return std::make_unique<ImmPlan>(*this);
}

std::unique_ptr<sim::BatchEstimator> ImmPlan::make_batch(const EstimatorCase& c) const {
  return sim::make_batch_imm(c.C, c.dt, options(c));
}

std::unique_ptr<sim::Estimator> ImmPlan::make_reference(const EstimatorCase& c) const {
  return std::make_unique<sim::InteractingMultipleModelFilter>(c.C, c.dt, options(c));
}

std::vector<TuningCandidate> ImmPlan::candidates(const CalibrationSettings& settings) const {
  std::vector<TuningCandidate> out;
  for (NoiseCandidate& n : noise_candidates(filter.noise, q_shape, settings)) {
    auto tried = std::make_unique<ImmPlan>(*this);
    tried->filter.noise = n.noise;
    out.push_back({std::move(n.settings), std::move(tried)});
  }
  return out;
}

std::vector<TuningAxis> ImmPlan::tuning_axes(const CalibrationSettings& settings) const {
  return noise_axes(q_shape, settings);
}

std::unique_ptr<EstimatorPlan> ImmPlan::candidate_at(const nlohmann::json& point) const {
  auto tried = std::make_unique<ImmPlan>(*this);
  tried->filter.noise = noise_at(filter.noise, q_shape, point);
  return tried;
}

EstimatorDescriptor imm_descriptor() {
  return {vocabulary::EstimatorId::Imm, "imm",
          [] { return std::unique_ptr<EstimatorSettings>(std::make_unique<ImmSettings>()); }};
}

}  // namespace hinfmc::study
