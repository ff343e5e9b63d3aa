#pragma once
// What the Kalman-type filters share: the noise model ([ekf] and [ukf] noise, q, r, p0,
// wrap_angles), how it becomes a filter's per-step covariances for one scenario (DESIGN.md
// §11), and the calibration candidates of a tuned one.
//
// Noise models (the same three for every Kalman-type filter):
//   matched  the scenario's true noise: ω is drawn once per sample and held over it, added
//            to ẋ on the rows the plant drives with it. With the rk4 and exact predictions
//            the filter maps it through its own step: Q_k = σ_ω² Γ_k Γ_kᵀ with Γ_k = ∂x⁺/∂ω
//            (sim/prediction.hpp) — for the RK4 nlpv plant, the noise the plant adds. With
//            the Euler prediction, as the Euler nlpv plant adds it: one step adds Δt·ω,
//            Q_d = (Δt σ_ω)² I; where ω enters the acceleration rows only (multibody, torque
//            input) a step adds Δt·ω to each rate and Δt²ω/2 to its angle: per joint
//            Q_d = (Δt σ_ω)² [[Δt²/4, Δt/2], [Δt/2, 1]]. R = σ_v² I.
//   paper    the paper's Q = q I, R = r I (q = r = 0.005) as rates of the Euler covariance
//            step: Q_d = Δt q I (what P + Δt(FP + PFᵀ + qI) adds per step), R = r I.
//   tuned    R matched; Q_d = q_d · shape with q_d (and the shape) chosen on calibration
//            trials: the grid's q_d for the matched shape, where it is not the identity,
//            and for the identity, which also absorbs the Euler model's discretization error.
//
// Thread safety: plain values and pure functions.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hinfmc/base/name_table.hpp"
#include "hinfmc/estimators/calibration_settings.hpp"
#include "hinfmc/estimators/estimator_descriptor.hpp"
#include "hinfmc/sim/estimators.hpp"

namespace hinfmc::study {

enum class NoiseModel { Matched, Paper, Tuned };

inline constexpr NameTable<NoiseModel, 3> kNoiseModelNames{{{{NoiseModel::Matched, "matched"},
                                                             {NoiseModel::Paper, "paper"},
                                                             {NoiseModel::Tuned, "tuned"}}}};

/// The keys every Kalman-type filter's table has.
struct FilterSettings {
  NoiseModel noise = NoiseModel::Matched;
  PredictionChoice prediction = PredictionChoice::Plant;
  double q = 0.005;  ///< the paper's Q = q I (noise = "paper")
  double r = 0.005;  ///< the paper's R = r I (noise = "paper")
  double p0 = 1.0;   ///< P₀ = p0 I
  bool wrap_angles = false;
  /// Reads noise (default `default_noise`), prediction, q, r, p0, wrap_angles; leaves the
  /// rest of the table to the caller.
  void read(TomlReader& reader, NoiseModel default_noise);
  nlohmann::json to_json() const;
  void validate() const;  ///< InvalidSetting naming the key
  /// "matched" and "tuned" take R = σ_v² I of the scenario.
  bool inverts_measurement_noise() const { return noise != NoiseModel::Paper; }
  /// The filter's options for one scenario (prediction, Q_d, R, P₀, wrapping); a tuned q_d
  /// is NaN.
  sim::DiscreteFilterOptions resolve(const ScenarioNoise& scenario) const;
};

/// Q_d (or the held noise's σ_ω²) and R of `settings.noise` for `scenario` (matched, paper),
/// or of the tuned q_d on the matched structure.
sim::KalmanNoise resolve_noise(const FilterSettings& settings, const ScenarioNoise& scenario,
                               double tuned_q_d);

/// One tuned noise of a calibration grid.
struct NoiseCandidate {
  nlohmann::json settings;  ///< {"q_d": …} and, when two shapes compete, "shape"
  sim::KalmanNoise noise;
};

/// Every q_d of the grid for each structure tried: the resolved (matched) shape when it is
/// not the identity and `vary_shape`, then the identity. R stays as resolved.
std::vector<NoiseCandidate> noise_candidates(const sim::KalmanNoise& resolved,
                                             const CalibrationSettings& calibration,
                                             bool vary_shape);

/// The grid's one numeric axis, q_d: log steps of the grid's ratio, within
/// [kMinTunedQ, kMaxTunedQ].
std::vector<TuningAxis> noise_axes(const CalibrationSettings& calibration);

/// The tuned noise of a candidate's settings ({"q_d", "shape"}), on `resolved`'s structure.
sim::KalmanNoise noise_at(const sim::KalmanNoise& resolved, const nlohmann::json& point);

}  // namespace hinfmc::study
