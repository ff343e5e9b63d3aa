#pragma once
// The interacting multiple-model filter ([imm]): sim::InteractingMultipleModelFilter over M
// payload hypotheses, one discrete EKF per mode on the nominal model re-linearized at that
// payload, with a declared Markov switching matrix — the textbook competitor for parameter
// uncertainty. Every mode shares the Kalman noise model of [ekf]'s keys (a tuned Q_d is one
// for all modes, calibrated like the EKF's).
//
// Hypotheses: `payloads = [0.5, 1.0, 2.0]` (kg), or "range" (the default): `modes` payloads
// evenly spaced over the payload range the tuning conditions declare ([calibration]
// conditions; a fixed payload gives every mode that payload). Switching: π_ii = `stay`,
// π_ij = (1 − stay)/(M − 1); μ₀ uniform.
//
// Thread safety: plain values.
#include <memory>
#include <vector>

#include "hinfmc/estimators/estimator_descriptor.hpp"
#include "hinfmc/estimators/kalman_noise.hpp"

namespace hinfmc::study {

inline constexpr int kMaxImmModes = 16;

struct ImmSettings final : EstimatorSettings {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Imm;
  FilterSettings filter;
  std::vector<double> payloads;  ///< declared hypotheses, kg; empty: "range"
  int modes = 3;                 ///< M for "range"
  double stay = 0.999;           ///< π_ii (a payload seldom changes: 10 s per switch)

  std::unique_ptr<EstimatorSettings> clone() const override;
  void read(TomlReader& reader) override;
  nlohmann::json to_json() const override;
  void validate() const override;
  Tuning tuning() const override;
  bool inverts_measurement_noise() const override { return filter.inverts_measurement_noise(); }
  std::unique_ptr<EstimatorPlan> resolve(const ScenarioNoise& noise) const override;
};

struct ImmPlan final : EstimatorPlan {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Imm;
  sim::DiscreteFilterOptions filter;  ///< every mode's
  QShape q_shape = QShape::Diagonal;
  std::vector<double> payloads;  ///< empty: `modes` spanning the case's tuning payload range
  int modes = 3;
  double stay = 0.999;

  /// The case's hypotheses (kg), in mode order.
  std::vector<double> hypotheses(const EstimatorCase& c) const;
  /// The filter's options for the case: a model per hypothesis, the switching matrix, μ₀.
  sim::ImmOptions options(const EstimatorCase& c) const;

  std::unique_ptr<EstimatorPlan> clone() const override;
  std::unique_ptr<sim::BatchEstimator> make_batch(const EstimatorCase& c) const override;
  std::unique_ptr<sim::Estimator> make_reference(const EstimatorCase& c) const override;
  std::vector<TuningCandidate> candidates(const CalibrationSettings& settings) const override;
  std::vector<TuningAxis> tuning_axes(const CalibrationSettings& settings) const override;
  std::unique_ptr<EstimatorPlan> candidate_at(const nlohmann::json& point) const override;
};

EstimatorDescriptor imm_descriptor();

}  // namespace hinfmc::study
