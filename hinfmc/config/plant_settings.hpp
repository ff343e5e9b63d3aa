#pragma once
// The plant a case simulates and the per-trial randomness of its model (DESIGN.md §4): the
// settings of [campaign] plants and [uncertainty], read by config/ and used by model/.
//
// Thread safety: plain values; validate() is pure.
#include <string>

#include "hinfmc/base/name_table.hpp"

namespace hinfmc::study {

enum class PlantKind { Nlpv, Multibody };
PlantKind parse_plant(const std::string& text);  // "nlpv" | "multibody"
std::string to_string(PlantKind plant);

/// Per-trial randomness of the plant (DESIGN.md §4). Estimators always use the nominal model.
struct UncertaintyModel {
  enum class Payload { Uniform, TruncatedNormal, Fixed };
  Payload payload = Payload::Uniform;
  double payload_min = 0.0;   ///< kg (Uniform, TruncatedNormal bounds)
  double payload_max = 1.0;   ///< kg
  double payload_mean = 0.5;  ///< kg (TruncatedNormal; Fixed uses it as the value)
  double payload_std = 0.2;   ///< kg (TruncatedNormal)
  /// ΔA₀ = s·L_φ·G/‖G‖₂ with G a 4×4 standard normal matrix and s ~ U(0, 1), so
  /// ‖ΔA(t)‖₂ ≤ L_φ; 0 disables the extra ΔA term.
  double delta_a_bound = 0.09;
  bool delta_a_time_varying = false;  ///< ΔA(t) = ΔA₀ cos(Ω t + φ), φ ~ U(0, 2π)
  double delta_a_frequency = 1.0;     ///< Ω, rad/s
  double link_mass_percent = 0.0;     ///< each link mass scaled by 1 + p/100·U(−1, 1)
  double link_length_percent = 0.0;   ///< each length (and com) scaled likewise
  /// InvalidSetting naming the field (e.g. "payload_max") when a value is impossible.
  void validate() const;
};

/// [noise]: the distribution of the process noise ω and of the measurement noise v. A draw
/// is σ·ξ with the scenario's σ (process_noise, measurement_noise) and ξ of the class:
///   gaussian   ξ ~ N(0, 1)
///   student-t  ξ = t_ν·√((ν − 2)/ν): Student's t with ν > 2 degrees of freedom, scaled to
///              unit variance (heavy tails at the variance the filters' R and Q assume)
///   outliers   ξ = z with probability 1 − ε and κ·z with probability ε, z ~ N(0, 1)
///              (ε-contaminated normal: σ is the clean part, variance 1 − ε + εκ²)
///   bounded    ξ ~ U(−b, b) (b = √3: unit variance), the amplitude-bounded disturbance
enum class NoiseClass { Gaussian, StudentT, Outliers, Bounded };

inline constexpr NameTable<NoiseClass, 4> kNoiseClassNames{{{{NoiseClass::Gaussian, "gaussian"},
                                                             {NoiseClass::StudentT, "student-t"},
                                                             {NoiseClass::Outliers, "outliers"},
                                                             {NoiseClass::Bounded, "bounded"}}}};

struct NoiseSettings {
  NoiseClass process = NoiseClass::Gaussian;
  NoiseClass measurement = NoiseClass::Gaussian;
  double nu = 4;                      ///< student-t: degrees of freedom ν > 2
  double outlier_rate = 0.05;         ///< outliers: ε in [0, 1]
  double outlier_scale = 10;          ///< outliers: κ >= 1
  double bound = 1.7320508075688772;  ///< bounded: b > 0 (√3)
  /// The variance of ξ for `kind` (1 for gaussian, student-t and bounded with b = √3).
  double variance(NoiseClass kind) const;
  /// InvalidSetting naming the field (e.g. "nu") when a value is impossible.
  void validate() const;
};

/// [calibration] conditions: the plant the estimators are tuned on, apart from the plant
/// their trials test them on ([uncertainty]). Every calibration (a tuned filter's Q, a
/// calibrated H∞ observer's r, α, w) and an `L_phi = "payload"` design see the tuning
/// conditions; the campaign's trials see the test conditions. So a study can ask the
/// robustness question: how an estimator tuned for one plant fares on another.
///   test      tuned on the test conditions (each estimator at its best where it is tested)
///   nominal   tuned on the nominal model the estimators carry: the arm's own payload,
///             no ΔA, no link perturbation
///   declared  tuned on a declared uncertainty: the table's keys (those of [uncertainty]),
///             the keys it does not give as [uncertainty] has them
///             and `noise = "test" | "gaussian"`: the trials' noise classes (the default) or
///             Gaussian noise at the same σ (a filter tuned as if the noise were Gaussian)
/// The nominal conditions have Gaussian noise.
struct TuningConditions {
  enum class Kind { Test, Nominal, Declared };
  Kind kind = Kind::Test;
  UncertaintyModel declared;    ///< the declared conditions (Declared only)
  bool gaussian_noise = false;  ///< Declared: tuned on Gaussian noise (noise = "gaussian")
};

/// The uncertainty the calibration trials sample under `tuning`, for test conditions `test`
/// on an arm whose nominal payload is `nominal_payload` (kg).
UncertaintyModel tuning_uncertainty(const TuningConditions& tuning, const UncertaintyModel& test,
                                    double nominal_payload);
/// The noise the calibration trials draw under `tuning`, for test noise `test`.
NoiseSettings tuning_noise(const TuningConditions& tuning, const NoiseSettings& test);

inline constexpr NameTable<TuningConditions::Kind, 2> kTuningConditionNames{
    {{{TuningConditions::Kind::Test, "test"}, {TuningConditions::Kind::Nominal, "nominal"}}}};

inline constexpr NameTable<PlantKind, 2> kPlantNames{
    {{{PlantKind::Nlpv, "nlpv"}, {PlantKind::Multibody, "multibody"}}}};
inline constexpr NameTable<UncertaintyModel::Payload, 3> kPayloadNames{
    {{{UncertaintyModel::Payload::Uniform, "uniform"},
      {UncertaintyModel::Payload::TruncatedNormal, "normal-truncated"},
      {UncertaintyModel::Payload::Fixed, "fixed"}}}};
/// [uncertainty] delta_a: whether ΔA(t) varies in time.
inline constexpr NameTable<bool, 2> kDeltaAKindNames{
    {{{false, "constant"}, {true, "time-varying"}}}};

}  // namespace hinfmc::study
