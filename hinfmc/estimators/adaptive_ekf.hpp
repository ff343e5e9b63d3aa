#pragma once
// The adaptive EKF ([aekf]): sim::AdaptiveExtendedKalmanFilter, the discrete EKF whose Q is
// estimated from a sliding window of its own innovations (innovation-based adaptive
// estimation, Mohamed & Schwarz). The robust counterpart of a tuned EKF: it needs no Q tuned
// for the plant it meets, only a window. Its initial Q is a Kalman noise model as in [ekf]
// ("matched" by default; "tuned" is refused: the filter estimates its Q itself); its window is
// declared (`window = 50`) or chosen by calibration (`window = "tuned"`, the default) within
// half the scenario's steps (a longer window would never fill, and the filter never adapt).
//
// Thread safety: plain values.
#include <memory>

#include "hinfmc/estimators/estimator_descriptor.hpp"
#include "hinfmc/estimators/kalman_noise.hpp"

namespace hinfmc::study {

/// The hard limits of the innovation window, in steps.
inline constexpr int kMinAdaptiveWindow = 2;
inline constexpr int kMaxAdaptiveWindow = 100000;

struct AdaptiveEkfSettings final : EstimatorSettings {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::AdaptiveEkf;
  FilterSettings filter;
  bool window_tuned = true;  ///< window = "tuned": chosen on the calibration trials
  int window = 50;           ///< the declared window, steps
  /// The calibration grid of a tuned window: steps, doubling.
  std::vector<double> window_grid = {8, 16, 32, 64, 128, 256};

  std::unique_ptr<EstimatorSettings> clone() const override;
  void read(TomlReader& reader) override;
  nlohmann::json to_json() const override;
  void validate() const override;
  Tuning tuning() const override { return window_tuned ? Tuning::Candidates : Tuning::None; }
  bool inverts_measurement_noise() const override { return filter.inverts_measurement_noise(); }
  std::unique_ptr<EstimatorPlan> resolve(const ScenarioNoise& noise) const override;
};

struct AdaptiveEkfPlan final : EstimatorPlan {
  static constexpr vocabulary::EstimatorId kId = vocabulary::EstimatorId::AdaptiveEkf;
  sim::AdaptiveFilterOptions options;
  std::vector<double> window_grid;
  /// The longest window the search may reach: half the scenario's steps, so that a chosen
  /// window fills (and the filter adapts) within the first half of every trial.
  int longest_window = kMaxAdaptiveWindow;

  std::unique_ptr<EstimatorPlan> clone() const override;
  std::unique_ptr<sim::BatchEstimator> make_batch(const EstimatorCase& c) const override;
  std::unique_ptr<sim::Estimator> make_reference(const EstimatorCase& c) const override;
  /// One candidate per window of the grid.
  std::vector<TuningCandidate> candidates(const CalibrationSettings& settings) const override;
  /// "window": log steps of the grid's ratio within [kMinAdaptiveWindow, kMaxAdaptiveWindow].
  std::vector<TuningAxis> tuning_axes(const CalibrationSettings& settings) const override;
  /// The window of `point`, rounded to whole steps.
  std::unique_ptr<EstimatorPlan> candidate_at(const nlohmann::json& point) const override;
};

EstimatorDescriptor adaptive_ekf_descriptor();

}  // namespace hinfmc::study
