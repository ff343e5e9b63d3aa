#pragma once
// Scenarios: what one trial simulates (DESIGN.md §5). `paper-1` and `paper-2` are the
// paper's §4.1 settings exactly; user scenarios come from [scenario.NAME] tables of the
// configuration file and start from paper-1's values.
//
// Common (paper): T = 10 s, Δt = 0.01 s, x₀ = 0, x̂₀ = [1, 1, 1, 1], ρ(t) = 0.5 + 0.5 sin t,
// ω_k = 5·10⁻³ N(0, I₄), v_k = 3·10⁻³ N(0, I_p) per sample, C = I (paper) or angles.
//   paper-1: B = I₄, u(t) = sin(2t)·1₄, Φ = 0.5 sin(x)
//   paper-2: B = diag(1, 1, 0.05, 0.05), u(t) = sin(4t)·1₄
// Both use the paper's input model (Bu on every row); `input = "torque"` drives the
// acceleration rows only.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "hinfmc/base/name_table.hpp"
#include "hinfmc/config/plant_settings.hpp"
#include "hinfmc/estimators/estimator_descriptor.hpp"
#include "hinfmc/sim/nlpv_model.hpp"

namespace hinfmc::study {

enum class Measurement { Full, Angles };
Measurement parse_measurement(const std::string& text);  // "full" | "angles"
std::string to_string(Measurement measurement);
sim::OutputMatrix output_matrix(Measurement measurement);

/// How the estimators' (and the nlpv plant's) ρ(t) is produced.
enum class ScheduleKind {
  Sine,      ///< ρ(t) = offset + amplitude·sin(frequency·t), clamped to [0, 1] (paper)
  Constant,  ///< ρ = offset
  Measured,  ///< ρ from the measured angles projected on the segment between the two
             ///< polytope operating points, clamped to [0, 1] (state scheduling)
};

/// The largest sample count N = T/Δt a scenario may have (a wrap and typo guard: 10⁸ samples
/// of one trial is ~1 h of computing).
constexpr double kMaxSteps = 1e8;

/// The noise stds a scenario may have: σ_v = 0 or within [kMinMeasurementNoise, kMaxNoise]
/// (R = σ_v² I stays invertible next to CPCᵀ's rounding), σ_w within [0, kMaxNoise] (the
/// squares and their products with a covariance stay within double's range).
constexpr double kMinMeasurementNoise = 1e-12;
constexpr double kMaxNoise = 1e6;

/// Whether a scenario's step is the one the observer was designed for (relative 1e-12).
inline bool same_step(double dt, double design_dt) {
  return std::abs(design_dt - dt) <= 1e-12 * std::max(std::abs(dt), std::abs(design_dt));
}

struct Scenario {
  std::string name = "paper-1";
  double duration = 10.0;  ///< T, s
  double dt = 0.01;        ///< Δt, s
  sim::State x0 = sim::State::Zero();
  sim::State x_hat0 = sim::State::Ones();
  sim::InputMatrix B = sim::InputMatrix::Identity(4, 4);
  /// u_i(t) = input_amplitude · sin(input_frequency·t + input_phase) for every channel i.
  double input_amplitude = 1.0;
  double input_frequency = 2.0;     ///< rad/s
  double input_phase = 0.0;         ///< rad
  double process_noise = 5e-3;      ///< std of ω per sample and state
  double measurement_noise = 3e-3;  ///< std of v per sample and output
  /// C = I or angles; set from [synthesis] measure for a campaign (the gains' C).
  Measurement measurement = Measurement::Full;
  double phi_gain = 0.5;  ///< a in Φ(x) = a·sin(x)
  ScheduleKind schedule = ScheduleKind::Sine;
  double rho_offset = 0.5, rho_amplitude = 0.5, rho_frequency = 1.0;
  /// How Bu, Φ, ΔA·x and ω enter the nlpv plant and every estimator's model: on every row
  /// (paper, as printed) or on the acceleration rows only (torque, as on the multibody arm).
  sim::InputModel input_model = sim::InputModel::Paper;
  /// What the estimators of this scenario's cases are tuned on, in place of [calibration]
  /// conditions (a scenario `conditions` key); empty: the campaign's. Two scenarios alike but
  /// for this make the mistuning axis of a study: tuned here, tested there, side by side.
  std::optional<TuningConditions> conditions;

  int steps() const;  ///< N = round(T / Δt); samples k = 0..N
  sim::Input input(double t) const;
  /// ρ for exogenous schedules (Sine, Constant); Measured is computed by the trial.
  double rho(double t) const;
  /// Throws InvalidSetting naming the field (e.g. "dt") when a value is impossible.
  void validate() const;
};

Scenario paper_scenario(int number);  // 1 or 2
/// "paper-1", "paper-2", or a user scenario from `user` by name; InputError otherwise.
Scenario find_scenario(const std::string& name, const std::vector<Scenario>& user);

inline constexpr NameTable<Measurement, 2> kMeasurementNames{
    {{{Measurement::Full, "full"}, {Measurement::Angles, "angles"}}}};
inline constexpr NameTable<ScheduleKind, 3> kScheduleNames{
    {{{ScheduleKind::Sine, "sine"},
      {ScheduleKind::Constant, "constant"},
      {ScheduleKind::Measured, "measured"}}}};

/// What the estimators' settings resolve against (estimators/): the scenario's step and noise
/// levels, with ω entering as `entry` says, on a plant that `plant_prediction` matches.
inline ScenarioNoise scenario_noise(const Scenario& scenario, ProcessNoiseEntry entry,
                                    sim::Prediction plant_prediction) {
  return {scenario.dt, scenario.process_noise, scenario.measurement_noise,
          entry,       plant_prediction,       scenario.steps()};
}

}  // namespace hinfmc::study
