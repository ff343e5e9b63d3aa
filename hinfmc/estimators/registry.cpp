#include "hinfmc/estimators/registry.hpp"

#include <stdexcept>
#include <string>

#include "hinfmc/estimators/adaptive_ekf.hpp"
#include "hinfmc/estimators/direct.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
#include "hinfmc/estimators/imm.hpp"
#include "hinfmc/estimators/ukf.hpp"

namespace hinfmc::study {

namespace {

std::array<EstimatorDescriptor, vocabulary::kEstimatorCount> registered() {
  // One line per estimator, in the vocabulary's order (checked below).
  const std::array<EstimatorDescriptor, vocabulary::kEstimatorCount> descriptors{{
      hinf_observer_descriptor(),
      ekf_descriptor(),
      ukf_descriptor(),
      direct_descriptor(),
      adaptive_ekf_descriptor(),
      imm_descriptor(),
  }};
  for (std::size_t i = 0; i < descriptors.size(); ++i)
    if (vocabulary::index_of(descriptors[i].id) != i)
      throw std::logic_error(
          "estimator registry: " + std::string(vocabulary::info(descriptors[i].id).name) +
          " is out of the vocabulary's order");
  return descriptors;
}

}  // namespace

const std::array<EstimatorDescriptor, vocabulary::kEstimatorCount>& estimator_descriptors() {
  static const auto descriptors = registered();
  return descriptors;
}

const EstimatorDescriptor& descriptor(vocabulary::EstimatorId id) {
  return estimator_descriptors()[vocabulary::index_of(id)];
}

EstimatorSettingsSet default_estimator_settings() {
  EstimatorSettingsSet settings;
  for (const EstimatorDescriptor& d : estimator_descriptors()) settings.set(d.id, d.defaults());
  return settings;
}

EstimatorPlanSet resolve_plans(const EstimatorSettingsSet& settings, const ScenarioNoise& noise) {
  EstimatorPlanSet plans;
  for (const EstimatorDescriptor& d : estimator_descriptors())
    plans.set(d.id, settings.at(d.id).resolve(noise));
  return plans;
}

}  // namespace hinfmc::study
