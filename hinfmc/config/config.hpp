#pragma once
// The hinfmc configuration file (TOML). One format for every subcommand; each reads the
// tables it needs. Documented in README.md ("Configuration file") and examples/arm.toml.
//
//   [arm]          physical parameters of the arm (sim::ArmParameters; SI units)
//   [polytope]     operating_points = [[θ1, θ2], ...]  (rad) — the vertex configurations at
//                  which the arm is linearized at rest; at least two.
//   [synthesis]    the observer LMI problem (SynthesisSettings)
//   [hinf] [ekf] [ukf]  each estimator's table, read by its settings (estimators/: the
//                  H∞ observer's tuning, the EKF's variant and noise model, the UKF's)
//   [calibration]  the trials "tuned" and "calibrated" choose on (CalibrationSettings) and
//                  the conditions they are drawn under (TuningConditions)
//   [metrics]      the steady-state window and the convergence band (MetricSettings)
//   [uncertainty]  per-trial payload, ΔA and link perturbations (UncertaintyModel)
//   [noise]        the classes of the process and measurement noise (NoiseSettings)
//   [simulation]   plant integrators and divergence threshold
//   [scenario.NAME] user scenarios; each starts from `base` (paper-1 or paper-2)
//   [sweep]        x (and y): a configuration key run over a list of values (SweepSettings)
//
// Every value is validated; a message names the file, table and key, and what was
// expected. Unknown tables and keys are errors.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hinfmc/config/metric_settings.hpp"
#include "hinfmc/config/plant_settings.hpp"
#include "hinfmc/config/scenario.hpp"
#include "hinfmc/estimators/calibration_settings.hpp"
#include "hinfmc/estimators/registry.hpp"
#include "hinfmc/sim/arm.hpp"
#include "hinfmc/sim/estimators.hpp"
#include "hinfmc/sim/plants.hpp"
#include "hinfmc/synthesis/formulations.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"

namespace hinfmc::study {

/// What `hinfmc synth` and every trial solve for the observer gains.
struct SynthesisSettings {
  synthesis::Formulation formulation = synthesis::Formulation::BoundedReal;
  Measurement measurement = Measurement::Full;  ///< C = I or angles only
  bool disk = true;           ///< Euler-stability disk for the observer's Δt (DESIGN.md §2c)
  double disk_radius = 0.9;   ///< r·Δt; the disk is |z + 1/Δt| < disk_radius/Δt
  double dt = 0.01;           ///< s; the observer's step (the scenarios' Δt)
  double alpha = 0.0;         ///< guaranteed decay rate, 1/s
  std::optional<double> L_f;  ///< absent: estimated for Φ = a·sin(x) (exactly a)
  double L_phi = 0.09;  ///< ‖ΔA‖₂ bound (paper formulation; also the trials' ΔA bound)
  /// L_phi = "payload": L_φ covers the campaign's payload range plus the ΔA bound (see
  /// payload_L_phi() in model/design.hpp); L_phi above is then ignored.
  bool L_phi_from_payload = false;
  bool P_at_least_identity = false;  ///< paper normalization P ⪰ I
  std::optional<double> kappa;       ///< paper gain bound ‖Yᵢ‖₂ ≤ κ
  double noise_weight = 1.0;         ///< bounded-real: weight w of the noise channel (wYᵢ column)
  bool structured = false;  ///< Φ = Gφ acting on the acceleration rows only (G = [e₂ e₄])
  /// Performance weight Q of the paper formulation (symmetric positive definite, 4×4);
  /// empty: identity.
  Eigen::MatrixXd Q;
  /// InvalidSetting naming the field (e.g. "disk_radius") when a value is impossible.
  void validate() const;
};

/// [campaign] and [metrics]: what a Monte Carlo campaign runs.
struct CampaignSettings {
  std::string name = "paper-scenarios";
  std::uint64_t seed = 1;
  std::int64_t trials = 100;  ///< trial indices 0..trials−1; each runs every plant × scenario
  std::vector<PlantKind> plants = {PlantKind::Nlpv, PlantKind::Multibody};
  std::vector<std::string> scenarios = {"paper-1", "paper-2"};
  /// The measurement configurations every scenario runs with (a campaign axis: each gets its
  /// own certified design); empty: [synthesis] measure alone.
  std::vector<Measurement> measurements;
  /// The estimators every trial runs, in this order (vocabulary/estimator_table.hpp); the first
  /// is compared with each of the others.
  std::vector<vocabulary::EstimatorId> estimators = vocabulary::default_estimators();
  std::int64_t block_size = 8;  ///< trial indices per database transaction
  /// InvalidSetting naming the field (e.g. "trials") when a value is impossible.
  /// Whether the campaign runs `estimator`.
  bool runs(vocabulary::EstimatorId estimator) const {
    return std::find(estimators.begin(), estimators.end(), estimator) != estimators.end();
  }
  void validate() const;
};

/// One swept configuration key ([sweep] x or y).
struct SweepAxisSettings {
  /// "table.key" or "scenario.NAME.key" ("scenario.*.key": every scenario of the file).
  std::string key;
  std::vector<double> values;  ///< strictly increasing
  bool log_scale = false;      ///< scale = "log": curves use a log axis (values > 0)
  bool integers = false;       ///< the values were TOML integers and are set as such
};

/// [sweep]: every point runs the campaign's trial indices with the same random streams
/// (common random numbers), the configuration at the point being the file with each axis
/// key set to the point's value. Points are numbered x-major: point = i_x · n_y + i_y.
struct SweepSettings {
  std::vector<SweepAxisSettings> axes;  ///< empty: no sweep; else x, then y
  bool active() const { return !axes.empty(); }
  std::int64_t points() const;
  /// The point's value on each axis.
  std::vector<double> point_values(std::int64_t point) const;
};

/// Upper bound on the points of a sweep (every point runs every trial index).
constexpr std::int64_t kMaxSweepPoints = 1000;

/// Upper bound on trials per campaign (a typo guard; 10⁸ nlpv trials is ~1 day on 2 cores).
constexpr std::int64_t kMaxTrials = 100000000;

struct Config {
  sim::ArmParameters arm;
  /// Vertex configurations (rad). Default: hanging (0, 0) and raised (π/4, π/4).
  std::vector<Eigen::Vector2d> operating_points;
  /// User-given nominal vertex matrices ([polytope] A = [A₁, A₂, ...], each 4×4 rows);
  /// when present they replace the arm's linearizations (one per operating point).
  std::vector<sim::StateMatrix> user_vertices;
  CampaignSettings campaign;
  MetricSettings metrics;  ///< [metrics]: steady-state window, convergence band
  SynthesisSettings synthesis;
  /// Every estimator's settings (estimators/registry.hpp), whether the campaign runs it or
  /// not: settings<EkfSettings>() is [ekf].
  EstimatorSettingsSet estimator_settings = default_estimator_settings();
  CalibrationSettings calibration;
  /// [calibration] conditions: what calibration tunes on (the trials test on `uncertainty`).
  TuningConditions tuning;
  UncertaintyModel uncertainty;  ///< the test conditions
  NoiseSettings noise;           ///< [noise]: the trials' noise classes
  sim::PlantIntegrator nlpv_integrator = sim::PlantIntegrator::RungeKutta4;
  sim::SimulationOptions multibody;
  double divergence_threshold = 1e3;
  std::vector<Scenario> scenarios;  ///< user scenarios ([scenario.NAME])
  SweepSettings sweep;              ///< [sweep] (inactive for a plain campaign)
  /// Where the configuration came from ("built-in default" or the file path).
  std::string source;
  /// The file's text as read (empty for the built-in default), for provenance.
  std::string text;
  /// Checks every setting, whoever built them: InvalidSetting naming the field by its
  /// table and key ("synthesis.dt", "scenario.heavy.duration", "campaign.scenarios").
  void validate() const;
  /// What trials need beyond validate(): exactly two operating points (ρ(t) schedules two
  /// vertices) and every campaign scenario stepping at the Δt the gains are certified for.
  /// InvalidSetting naming the field. Checked by run_campaign() before any design.
  void validate_for_trials() const;
  /// campaign.measurements, or [synthesis] measure when it is empty.
  template <typename S>
  S& settings() {
    return estimator_settings.get<S>();
  }
  template <typename S>
  const S& settings() const {
    return estimator_settings.get<S>();
  }
  /// The uncertainty the calibration trials and an `L_phi = "payload"` design see (the
  /// campaign's [calibration] conditions).
  UncertaintyModel tuning_uncertainty() const {
    return study::tuning_uncertainty(tuning, uncertainty, arm.payload);
  }
  /// The noise the calibration trials draw.
  NoiseSettings tuning_noise() const { return study::tuning_noise(tuning, noise); }
  /// The tuning conditions of `scenario`'s cases: its own, or [calibration]'s.
  const TuningConditions& tuning_of(const Scenario& scenario) const {
    return scenario.conditions ? *scenario.conditions : tuning;
  }
  UncertaintyModel tuning_uncertainty(const Scenario& scenario) const {
    return study::tuning_uncertainty(tuning_of(scenario), uncertainty, arm.payload);
  }
  NoiseSettings tuning_noise(const Scenario& scenario) const {
    return study::tuning_noise(tuning_of(scenario), noise);
  }
  std::vector<Measurement> campaign_measurements() const {
    return campaign.measurements.empty() ? std::vector<Measurement>{synthesis.measurement}
                                         : campaign.measurements;
  }
};

/// Every effective setting as canonical JSON (sorted keys, full precision): stored with a
/// campaign, compared on --resume and shown in reports.
nlohmann::json to_json(const Config& config);

/// Tuning conditions as stored: "test", "nominal", or the declared table's keys.
nlohmann::json to_json(const TuningConditions& tuning);

/// A stored configuration (a campaign's config_json, a baseline's "config") with the keys
/// an earlier hinfmc did not write filled in by the value that meant its behaviour
/// (`simulation.multibody_steps` = 1, before rk4 existed; `prediction` = "euler" in [hinf],
/// [ekf] and [ukf], before the estimators could predict otherwise), so that comparing it with
/// to_json() of today's settings sees only real differences. Anything else is unchanged.
nlohmann::json comparable_config(nlohmann::json stored);

/// The first setting in which two configurations differ, for messages, e.g. with the names
/// "stored campaign" and "this run": "simulation.multibody_integrator: \"rk-merson\" in the
/// stored campaign, \"rk4\" in this run"; empty when they are equal.
std::string config_difference(const nlohmann::json& there, const nlohmann::json& here,
                              const std::string& there_name, const std::string& here_name);

/// The built-in default: the nominal arm of sim::ArmParameters and its two vertex points.
Config default_config();

/// The configuration at one point of config.sweep: the file's text read again with every axis
/// key set to the point's value and without [sweep], validated like the file itself
/// (InputError naming the point when a value is refused). `source` names the point. Tuning
/// conditions ([calibration] and a scenario's `conditions`) stay the file's: a sweep moves
/// the test, not what the estimators were tuned on.
Config sweep_point_config(const Config& config, std::int64_t point);

/// Reads and validates a configuration file. Throws InputError.
Config load_config(const std::string& path);

/// Same, from TOML text; `name` labels messages (a file name).
Config parse_config(const std::string& text, const std::string& name);

/// Whether `config` asks for any calibration of the estimators it runs (a tuned filter's
/// noise, or a calibrated H∞ observer): model/calibration.hpp does it.
bool needs_calibration(const Config& config);

}  // namespace hinfmc::study
