#pragma once
// The trivial baseline: measured states read from y, rates by backward differences
// (sim::DirectEstimator). Nothing to configure, nothing to tune.
//
// Thread safety: plain values.
#include <memory>

#include "hinfmc/estimators/estimator_descriptor.hpp"

namespace hinfmc::study {

struct DirectSettings final : EstimatorSettings {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Direct;
  std::unique_ptr<EstimatorSettings> clone() const override;
  void read(TomlReader& reader) override;  ///< never called: it has no table
  nlohmann::json to_json() const override { return nlohmann::json::object(); }
  void validate() const override {}
  std::unique_ptr<EstimatorPlan> resolve(const ScenarioNoise& noise) const override;
};

struct DirectPlan final : EstimatorPlan {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Direct;
  std::unique_ptr<EstimatorPlan> clone() const override;
  std::unique_ptr<sim::BatchEstimator> make_batch(const EstimatorCase& c) const override;
  std::unique_ptr<sim::Estimator> make_reference(const EstimatorCase& c) const override;
};

EstimatorDescriptor direct_descriptor();

}  // namespace hinfmc::study
