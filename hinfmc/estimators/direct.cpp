#include "hinfmc/estimators/direct.hpp"

#include <stdexcept>

namespace hinfmc::study {

std::unique_ptr<EstimatorSettings> DirectSettings::clone() const {
  return std::make_unique<DirectSettings>(*this);
}

void DirectSettings::read(TomlReader& /*reader*/) {
  throw std::logic_error("the direct estimator has no configuration table");
}

std::unique_ptr<EstimatorPlan> DirectSettings::resolve(const ScenarioNoise& /*noise*/) const {
  return std::make_unique<DirectPlan>();
}

std::unique_ptr<EstimatorPlan> DirectPlan::clone() const {
  return std::make_unique<DirectPlan>(*this);
}

std::unique_ptr<sim::BatchEstimator> DirectPlan::make_batch(const EstimatorCase& c) const {
  return sim::make_batch_direct(c.C, c.dt);
}

std::unique_ptr<sim::Estimator> DirectPlan::make_reference(const EstimatorCase& c) const {
  return std::make_unique<sim::DirectEstimator>(c.C, c.dt);
}

EstimatorDescriptor direct_descriptor() {
  return {vocabulary::EstimatorId::Direct, nullptr,
          [] { return std::unique_ptr<EstimatorSettings>(std::make_unique<DirectSettings>()); }};
}

}  // namespace hinfmc::study
