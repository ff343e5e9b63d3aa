#pragma once
// The estimators' settings as a campaign configures them ([hinf], [ekf], [ukf],
// [calibration]; README "Estimators"), and how a noise model becomes the filters' per-step
// covariances for one scenario (DESIGN.md §11).
//
// Noise models (the same three for the EKF and the UKF):
//   matched  the scenario's true noise: ω is drawn once per sample and held over it. The nlpv
//            plant adds it to every row of ẋ, so one step adds Δt·ω: Q_d = (Δt σ_ω)² I. The
//            multibody plant applies its acceleration rows only (ω₂, ω₄ as joint
//            accelerations), so a step adds Δt·ω to each rate and Δt²ω/2 to its angle:
//            per joint Q_d = (Δt σ_ω)² [[Δt²/4, Δt/2], [Δt/2, 1]]. R = σ_v² I.
//   paper    the paper's Q = q I, R = r I (q = r = 0.005) as rates of the Euler covariance
//            step: Q_d = Δt q I (what P + Δt(FP + PFᵀ + qI) adds per step), R = r I.
//   tuned    R matched; Q_d = q_d I with q_d chosen on calibration trials (Calibration).
//
// Thread safety: plain values and pure functions.
#include <cstdint>
#include <vector>

#include "hinfmc/base/name_table.hpp"
#include "hinfmc/sim/estimators.hpp"

namespace hinfmc::study {

struct Scenario;

enum class NoiseModel { Matched, Paper, Tuned };

enum class EkfVariant {
  Discrete,  ///< the EKF of the model it runs (default; sim::DiscreteExtendedKalmanFilter)
  Paper,     ///< §3.5 as printed, for the reproduction (sim::PaperExtendedKalmanFilter)
};

/// What the Kalman filters share: the noise model, the paper's q and r, P₀, angle wrapping.
struct FilterSettings {
  NoiseModel noise = NoiseModel::Matched;
  double q = 0.005;  ///< the paper's Q = q I (noise = "paper")
  double r = 0.005;  ///< the paper's R = r I (noise = "paper")
  double p0 = 1.0;   ///< P₀ = p0 I
  bool wrap_angles = false;
  void validate() const;  ///< InvalidSetting naming the key
};

/// [ekf]
struct EkfSettings {
  EkfVariant variant = EkfVariant::Discrete;
  FilterSettings filter;
  double p_max = 100.0;                  ///< paper variant only: the covariance bound
  double clip = 3.14159265358979323846;  ///< paper variant only: x̂ clipped to ±clip
  void validate() const;
};

/// [ukf]
struct UkfSettings {
  FilterSettings filter;
  double alpha = 1e-3, beta = 2.0, kappa = 0.0;  ///< sim::UnscentedOptions
  void validate() const;
};

enum class HinfTuning {
  Fixed,       ///< the [synthesis] design as configured
  Calibrated,  ///< disk radius, α and noise weight chosen on the calibration trials
};

/// [hinf]: the free design parameters' grids searched by `tuning = "calibrated"`; each
/// candidate is a full synthesis with [synthesis]'s other settings, certified or discarded.
struct HinfSettings {
  HinfTuning tuning = HinfTuning::Fixed;
  std::vector<double> disk_radii = {0.5, 0.7, 0.9};
  std::vector<double> alphas = {0.0, 1.0, 4.0};
  std::vector<double> noise_weights = {0.1, 1.0, 10.0};
  void validate() const;
};

/// [calibration]: the trials on which "tuned" noise and "calibrated" H∞ designs are chosen.
/// Their trial indices start at kCalibrationFirstIndex, so their random streams never
/// coincide with a campaign's (whose indices are < kMaxTrials). The rule, for every tuned
/// estimator alike: the candidate with the smallest mean over calibration trials of
/// Σ_j mean_{t >= from} (x_j − x̂_j)²; a candidate that diverges in any calibration trial is
/// out. Ties go to the first candidate in grid order.
struct CalibrationSettings {
  std::int64_t trials = 8;
  double from = 1.0;  ///< s: the criterion skips the initial transient every estimator shares
  /// q_d grid of the tuned filters: log-spaced, `q_points` values from q_min to q_max.
  double q_min = 1e-10, q_max = 1e-2;
  int q_points = 17;
  std::vector<double> q_grid() const;
  void validate() const;
};

inline constexpr std::uint64_t kCalibrationFirstIndex = std::uint64_t{1} << 62;

/// Where a plant adds ω (sim/plants.hpp): to every row of ẋ (nlpv), or as joint
/// accelerations only (multibody: a rigid arm's kinematic rows take no force).
enum class ProcessNoiseEntry { EveryState, Accelerations };

/// Q_d and R of `noise` for `scenario` on a plant that adds ω as `entry` says (matched,
/// paper), or of the tuned q_d (shape I).
sim::KalmanNoise resolve_noise(const FilterSettings& settings, const Scenario& scenario,
                               ProcessNoiseEntry entry, double tuned_q_d);

inline constexpr NameTable<EkfVariant, 2> kEkfVariantNames{
    {{{EkfVariant::Discrete, "discrete"}, {EkfVariant::Paper, "paper"}}}};
inline constexpr NameTable<NoiseModel, 3> kNoiseModelNames{{{{NoiseModel::Matched, "matched"},
                                                             {NoiseModel::Paper, "paper"},
                                                             {NoiseModel::Tuned, "tuned"}}}};
inline constexpr NameTable<HinfTuning, 2> kHinfTuningNames{
    {{{HinfTuning::Fixed, "fixed"}, {HinfTuning::Calibrated, "calibrated"}}}};

}  // namespace hinfmc::study
