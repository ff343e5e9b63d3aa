#pragma once
// The unscented Kalman filter ([ukf]): scaled sigma points of Wan & van der Merwe
// (sim::UnscentedKalmanFilter).
//
// Thread safety: plain values.
#include <memory>

#include "hinfmc/estimators/estimator_descriptor.hpp"
#include "hinfmc/estimators/kalman_noise.hpp"

namespace hinfmc::study {

struct UkfSettings final : EstimatorSettings {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Ukf;
  FilterSettings filter;
  double alpha = 1e-3, beta = 2.0, kappa = 0.0;  ///< sim::UnscentedOptions

  std::unique_ptr<EstimatorSettings> clone() const override;
  void read(TomlReader& reader) override;
  nlohmann::json to_json() const override;
  void validate() const override;
  Tuning tuning() const override;
  bool inverts_measurement_noise() const override { return filter.inverts_measurement_noise(); }
  std::unique_ptr<EstimatorPlan> resolve(const ScenarioNoise& noise) const override;
};

struct UkfPlan final : EstimatorPlan {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Ukf;
  sim::UnscentedOptions options;
  QShape q_shape = QShape::Diagonal;  ///< of a tuned Q_d

  std::unique_ptr<EstimatorPlan> clone() const override;
  std::unique_ptr<sim::BatchEstimator> make_batch(const EstimatorCase& c) const override;
  std::unique_ptr<sim::Estimator> make_reference(const EstimatorCase& c) const override;
  std::vector<TuningCandidate> candidates(const CalibrationSettings& settings) const override;
  std::vector<TuningAxis> tuning_axes(const CalibrationSettings& settings) const override;
  std::unique_ptr<EstimatorPlan> candidate_at(const nlohmann::json& point) const override;
};

EstimatorDescriptor ukf_descriptor();

}  // namespace hinfmc::study
