#pragma once
// The extended Kalman filter ([ekf]): the discrete EKF of the model it runs
// (sim::DiscreteExtendedKalmanFilter, the default), or the paper's §3.5 as printed
// (sim::PaperExtendedKalmanFilter, for the reproduction).
//
// Thread safety: plain values.
#include <memory>

#include "hinfmc/base/name_table.hpp"
#include "hinfmc/estimators/estimator_descriptor.hpp"
#include "hinfmc/estimators/kalman_noise.hpp"

namespace hinfmc::study {

enum class EkfVariant {
  Discrete,  ///< the EKF of the model it runs (default)
  Paper,     ///< §3.5 as printed, for the reproduction
};

inline constexpr NameTable<EkfVariant, 2> kEkfVariantNames{
    {{{EkfVariant::Discrete, "discrete"}, {EkfVariant::Paper, "paper"}}}};

struct EkfSettings final : EstimatorSettings {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Ekf;
  EkfVariant variant = EkfVariant::Discrete;
  FilterSettings filter;
  double p_max = 100.0;                  ///< paper variant only: the covariance bound
  double clip = 3.14159265358979323846;  ///< paper variant only: x̂ clipped to ±clip

  std::unique_ptr<EstimatorSettings> clone() const override;
  /// The paper's variant is run as printed unless told otherwise: its q and r by default.
  void read(TomlReader& reader) override;
  nlohmann::json to_json() const override;
  void validate() const override;
  Tuning tuning() const override;
  bool inverts_measurement_noise() const override { return filter.inverts_measurement_noise(); }
  std::unique_ptr<EstimatorPlan> resolve(const ScenarioNoise& noise) const override;
};

/// Both variants' options for one case; the paper's takes the scalar q = q_d/Δt (a matched
/// multibody shape is lost: its Q is q I; a tuned one is scalar).
struct EkfPlan final : EstimatorPlan {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Ekf;
  EkfVariant variant = EkfVariant::Discrete;
  double dt = 0.01;
  sim::DiscreteFilterOptions options;  ///< the discrete variant
  sim::PaperEkfOptions paper;          ///< the paper's variant
  QShape q_shape = QShape::Diagonal;   ///< of a tuned Q_d

  std::unique_ptr<EstimatorPlan> clone() const override;
  std::unique_ptr<sim::BatchEstimator> make_batch(const EstimatorCase& c) const override;
  std::unique_ptr<sim::Estimator> make_reference(const EstimatorCase& c) const override;
  /// The tuned noise's grid in its shape (the paper's variant: scalar).
  std::vector<TuningCandidate> candidates(const CalibrationSettings& settings) const override;
  std::vector<TuningAxis> tuning_axes(const CalibrationSettings& settings) const override;
  std::unique_ptr<EstimatorPlan> candidate_at(const nlohmann::json& point) const override;
  /// Q_d = noise for both variants (the paper's as q = q_d/Δt, R = r).
  void set_noise(const sim::KalmanNoise& noise);
};

EstimatorDescriptor ekf_descriptor();

}  // namespace hinfmc::study
