#pragma once
// The polytopic H∞ observer ([hinf]; paper eq. 4, 30; sim::HinfObserver). Its gains are not
// settings: the design step (model/design.hpp) solves the [synthesis] LMIs for each case and
// certifies them; a calibrated observer chooses among the designs of [hinf]'s grids
// (model/calibration.cpp).
//
// Thread safety: plain values.
#include <memory>
#include <vector>

#include "hinfmc/base/name_table.hpp"
#include "hinfmc/estimators/estimator_descriptor.hpp"

namespace hinfmc::study {

enum class HinfTuning {
  Fixed,       ///< the [synthesis] design as configured
  Calibrated,  ///< disk radius, α and noise weight chosen on the calibration trials
};

inline constexpr NameTable<HinfTuning, 2> kHinfTuningNames{
    {{{HinfTuning::Fixed, "fixed"}, {HinfTuning::Calibrated, "calibrated"}}}};

/// [hinf]: the free design parameters' grids searched by `tuning = "calibrated"`; each
/// candidate is a full synthesis with [synthesis]'s other settings, certified or discarded.
struct HinfSettings final : EstimatorSettings {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Hinf;
  HinfTuning tuning_mode = HinfTuning::Fixed;
  /// The Euler form by default: the one its certificate covers (sim::HinfObserver).
  PredictionChoice prediction = PredictionChoice::Euler;
  std::vector<double> disk_radii = {0.5, 0.7, 0.9};
  std::vector<double> alphas = {0.0, 1.0, 4.0};
  std::vector<double> noise_weights = {0.1, 1.0, 10.0};

  std::unique_ptr<EstimatorSettings> clone() const override;
  void read(TomlReader& reader) override;
  nlohmann::json to_json() const override;
  void validate() const override;
  Tuning tuning() const override;
  std::unique_ptr<EstimatorPlan> resolve(const ScenarioNoise& noise) const override;
  /// The calibrated design's axes: disk radius r (in [10⁻³, 0.999], 1 − r halving going up),
  /// α (within [0, 1000] 1/s) and the noise weight w (within [10⁻⁶, 10⁶]), log steps.
  std::vector<TuningAxis> tuning_axes() const;
};

/// The case's certified gains L1, L2 with the resolved prediction.
struct HinfPlan final : EstimatorPlan {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::Hinf;
  sim::Prediction prediction = sim::Prediction::Euler;
  std::unique_ptr<EstimatorPlan> clone() const override;
  std::unique_ptr<sim::BatchEstimator> make_batch(const EstimatorCase& c) const override;
  std::unique_ptr<sim::Estimator> make_reference(const EstimatorCase& c) const override;
};

EstimatorDescriptor hinf_observer_descriptor();

}  // namespace hinfmc::study
