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
//   tuned    R matched; Q_d chosen on calibration trials in the shape `q_shape` says:
//              scalar        q_d I: one q_d from the grid;
//              acceleration  q_d S, S per joint (θ, θ̇) the covariance of a held
//                            acceleration, Δt²[[Δt²/4, Δt/2], [Δt/2, 1]] / Δt²: one q_d;
//              diagonal      diag(q_1, …, q_4): the scalar grid first (q_j all equal), then
//                            a compass search on the grid's log lattice from the best so
//                            far (steps doubling outward, halving inward), all on the same
//                            calibration trials, until no one-step move of one q_j lowers
//                            the criterion by more than a tie (model/calibration.cpp; each
//                            q_j within [1e-30, 1e10]).
//
// Thread safety: plain values and pure functions.
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hinfmc/base/name_table.hpp"
#include "hinfmc/estimators/calibration_settings.hpp"
#include "hinfmc/estimators/estimator_descriptor.hpp"
#include "hinfmc/sim/estimators.hpp"

namespace hinfmc::study {

enum class NoiseModel { Matched, Paper, Tuned };

/// The shape of a tuned Q_d (above).
enum class QShape { Scalar, Diagonal, Acceleration };

inline constexpr NameTable<QShape, 3> kQShapeNames{{{{QShape::Scalar, "scalar"},
                                                     {QShape::Diagonal, "diagonal"},
                                                     {QShape::Acceleration, "acceleration"}}}};

/// The keys of a diagonal Q_d's entries in a candidate's settings: "q_x1" … "q_x4".
inline constexpr std::array<const char*, 4> kDiagonalQKeys{"q_x1", "q_x2", "q_x3", "q_x4"};

inline constexpr NameTable<NoiseModel, 3> kNoiseModelNames{{{{NoiseModel::Matched, "matched"},
                                                             {NoiseModel::Paper, "paper"},
                                                             {NoiseModel::Tuned, "tuned"}}}};

/// The keys every Kalman-type filter's table has.
struct FilterSettings {
  NoiseModel noise = NoiseModel::Matched;
  PredictionChoice prediction = PredictionChoice::Plant;
  QShape q_shape = QShape::Diagonal;  ///< the shape of a tuned Q_d (noise = "tuned")
  double q = 0.005;                   ///< the paper's Q = q I (noise = "paper")
  double r = 0.005;                   ///< the paper's R = r I (noise = "paper")
  double p0 = 1.0;                    ///< P₀ = p0 I
  bool wrap_angles = false;
  /// Reads noise (default `default_noise`), prediction, q_shape (default `default_shape`),
  /// q, r, p0, wrap_angles; leaves the rest of the table to the caller.
  void read(TomlReader& reader, NoiseModel default_noise, QShape default_shape);
  nlohmann::json to_json() const;
  void validate() const;  ///< InvalidSetting naming the key
  /// "matched" and "tuned" take R = σ_v² I of the scenario.
  bool inverts_measurement_noise() const { return noise != NoiseModel::Paper; }
  /// The filter's options for one scenario (prediction, Q_d, R, P₀, wrapping); a tuned q_d
  /// is NaN.
  sim::DiscreteFilterOptions resolve(const ScenarioNoise& scenario) const;
};

/// Q_d (or the held noise's σ_ω²) and R of `settings.noise` for `scenario` (matched, paper);
/// for a tuned one R matched and Q_d NaN until calibration chooses it.
sim::KalmanNoise resolve_noise(const FilterSettings& settings, const ScenarioNoise& scenario);

/// One tuned noise of a calibration grid.
struct NoiseCandidate {
  nlohmann::json settings;  ///< {"q_d": …}, or {"q_x1": …, …, "q_x4": …} for a diagonal Q_d
  sim::KalmanNoise noise;
};

/// The initial grid of a tuned Q_d of shape `shape`: every q_d of the grid (for a diagonal
/// Q_d every q_j equal to it). R stays as resolved.
std::vector<NoiseCandidate> noise_candidates(const sim::KalmanNoise& resolved, QShape shape,
                                             const CalibrationSettings& calibration);

/// The grid's numeric axes: q_d, or q_x1 … q_x4 for a diagonal Q_d; log steps of the grid's
/// ratio, within [kMinTunedQ, kMaxTunedQ].
std::vector<TuningAxis> noise_axes(QShape shape, const CalibrationSettings& calibration);

/// The tuned noise of a candidate's settings ({"q_d"} or {"q_x1", …}) in shape `shape`.
sim::KalmanNoise noise_at(const sim::KalmanNoise& resolved, QShape shape,
                          const nlohmann::json& point);

}  // namespace hinfmc::study
