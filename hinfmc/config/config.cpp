#include "hinfmc/config/config.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/base/toml_reader.hpp"
#include "hinfmc/config/setting_names.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
#include "hinfmc/sim/arm_closed_form.hpp"
#include "hinfmc/vocabulary/name_rule.hpp"

namespace hinfmc::study {

namespace {

// The stored forms of settings shared by several tables (defined with to_json() below).
nlohmann::json uncertainty_json(const UncertaintyModel& u);
nlohmann::json conditions_json(const TuningConditions& tuning);

constexpr double kPi = 3.14159265358979323846;

void read_arm(TomlReader& reader, sim::ArmParameters& arm) {
  arm.link_mass = reader.pair("link_mass", arm.link_mass);
  arm.link_length = reader.pair("link_length", arm.link_length);
  arm.com = reader.pair("com", arm.com);
  arm.inertia_about_com = reader.pair("inertia_about_com", arm.inertia_about_com);
  arm.friction = reader.pair("friction", arm.friction);
  arm.payload = reader.number("payload", arm.payload);
  arm.gravity = reader.number("gravity", arm.gravity);
  reader.reject_unknown_keys();
  try {
    arm.validate();
  } catch (const std::invalid_argument& error) {
    // ArmParameters names the field as "arm.<key>"; add the file.
    throw InputError(reader.where() + " " + std::string(error.what()).substr(4));
  }
}

sim::StateMatrix read_matrix4(TomlReader& reader, const std::string& key, const toml::node& node,
                              const std::string& what) {
  const auto* rows = node.as_array();
  if (!rows || rows->size() != 4) reader.fail(key, what + ": expected 4 rows of 4 numbers");
  sim::StateMatrix M;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto* row = (*rows)[i].as_array();
    if (!row || row->size() != 4) reader.fail(key, what + ": expected 4 rows of 4 numbers");
    for (std::size_t j = 0; j < 4; ++j) {
      const toml::node& element = (*row)[j];
      double value;
      if (const auto* f = element.as_floating_point())
        value = f->get();
      else if (const auto* n = element.as_integer())
        value = static_cast<double>(n->get());
      else
        reader.fail(key, what + ": expected numbers");
      if (!std::isfinite(value)) reader.fail(key, what + ": expected finite numbers");
      M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = value;
    }
  }
  return M;
}

void validate_operating_points(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 2)
    throw InvalidSetting("operating_points", std::to_string(points.size()) + " points",
                         "at least 2 operating points [θ1, θ2]");
  for (const Eigen::Vector2d& q : points)
    if (!(std::abs(q[0]) <= 2 * kPi && std::abs(q[1]) <= 2 * kPi))
      throw InvalidSetting("operating_points",
                           "[" + setting_text(q[0]) + ", " + setting_text(q[1]) + "]",
                           "angles in radians within [-2π, 2π]");
  // Coincident vertices span no polytope: the scheduling variable ρ (measured: the position
  // along the segment between them) would be 0/0 and every estimator NaN from the start.
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j)
      if ((points[i] - points[j]).norm() < 1e-9)
        throw InvalidSetting(
            "operating_points",
            "[" + setting_text(points[i][0]) + ", " + setting_text(points[i][1]) + "] twice",
            "distinct operating points (the polytope's vertices)");
}

/// The Lipschitz constants the bounded-real LMI resolves: its S-procedure multiplier ε grows
/// like 1/L_f (at L_f = 1e-9 Ipopt no longer centres), and L_f² must stay far inside double.
constexpr double kMinLipschitz = 1e-6;
constexpr double kMaxLipschitz = 1e6;

/// The largest h·|λ| the fixed-step rk4 is let run at, λ the fastest eigenvalue of the
/// nominal arm linearized at rest at the operating points and at the hanging rest. At the
/// default arm h·|λ| = 0.11 (10 ms, |λ| = 10.6 /s), where the metrics agree with RK-Merson at
/// 10⁻¹⁰ to 3·10⁻⁶ (tests/model/multibody_accuracy_test.cpp); RK4's error grows like
/// (h·|λ|)⁴, so at this bound it is about 30 times that. (RK4 itself is stable to ≈ 2.8.)
constexpr double kMaxRk4StepTimesRate = 0.25;

/// A guard, not a proof: a stiff arm (heavy friction on a light link, a tiny inertia) makes
/// the multibody trials' fixed rk4 step inaccurate long before it is unstable, which an
/// error-controlled integrator would have absorbed by stepping smaller. Refused naming the
/// steps per sample that bring h·|λ| back under kMaxRk4StepTimesRate.
void validate_multibody_step(const Config& config) {
  const bool multibody = std::find(config.campaign.plants.begin(), config.campaign.plants.end(),
                                   PlantKind::Multibody) != config.campaign.plants.end();
  if (!multibody || config.multibody.integrator != sim::Integrator::RungeKutta4) return;
  const sim::ClosedFormArm arm(config.arm);
  double fastest = 0;
  std::vector<Eigen::Vector2d> points = config.operating_points;
  points.push_back(Eigen::Vector2d::Zero());
  for (const Eigen::Vector2d& q : points) {
    const Eigen::Matrix4d A = arm.linearize_at_rest(q).A;
    fastest = std::max(fastest,
                       Eigen::EigenSolver<Eigen::Matrix4d>(A).eigenvalues().cwiseAbs().maxCoeff());
  }
  double dt = config.synthesis.dt;
  for (const std::string& name : config.campaign.scenarios)
    dt = std::max(dt, find_scenario(name, config.scenarios).dt);
  const int steps = config.multibody.steps_per_sample;
  if (dt / steps * fastest <= kMaxRk4StepTimesRate) return;
  const int needed = static_cast<int>(std::ceil(dt * fastest / kMaxRk4StepTimesRate));
  throw InvalidSetting(
      "simulation.multibody_steps", std::to_string(steps),
      "at least " + std::to_string(needed) + " rk4 steps per " + setting_text(dt) +
          " s sample for this arm (its fastest mode, |λ| = " + setting_text(fastest) +
          " /s, needs h·|λ| <= " + setting_text(kMaxRk4StepTimesRate) +
          "), or multibody_integrator = \"rk-merson\"");
}

/// rk4 steps per 10 ms sample beyond this would be 10 µs steps: far past any accuracy need.
constexpr int kMaxMultibodySteps = 1000;

void validate_simulation(const Config& config) {
  if (!(config.multibody.accuracy > 0 && config.multibody.accuracy < 1))
    throw InvalidSetting("multibody_accuracy", setting_text(config.multibody.accuracy),
                         "0 < accuracy < 1");
  const int steps = config.multibody.steps_per_sample;
  if (steps < 1 || steps > kMaxMultibodySteps)
    throw InvalidSetting("multibody_steps", std::to_string(steps),
                         "an integer 1 <= multibody_steps <= 1000 (rk4 steps per sample)");
  if (!(config.divergence_threshold > 0))
    throw InvalidSetting("divergence_threshold", setting_text(config.divergence_threshold),
                         "a value > 0");
}

/// Every arm a trial can sample (the payload range, the link perturbations' extremes) must be
/// one the arm model accepts, or the trials would fail one by one instead of the file.
void validate_sampled_arms(const Config& config) {
  const UncertaintyModel& u = config.uncertainty;
  auto check = [&](const std::string& field, double value, const sim::ArmParameters& arm) {
    try {
      arm.validate();
    } catch (const std::invalid_argument& error) {
      throw InvalidSetting(
          "uncertainty." + field, setting_text(value),
          std::string("a value keeping every sampled arm valid (at its extreme, ") + error.what() +
              ")");
    }
  };
  sim::ArmParameters arm = config.arm;
  arm.payload = u.payload == UncertaintyModel::Payload::Fixed ? u.payload_mean : u.payload_max;
  check(u.payload == UncertaintyModel::Payload::Fixed ? "payload_mean" : "payload_max", arm.payload,
        arm);
  // The perturbations scale each link's mass by 1 ± p_m and its lengths by 1 ± p_l, its
  // inertia by both: the four extremes bound every draw. Masses alone first, to name the key.
  for (const double length_percent : {0.0, u.link_length_percent})
    for (const double mass_sign : {-1.0, 1.0})
      for (const double length_sign : {-1.0, 1.0}) {
        arm = config.arm;
        const double mass_scale = 1.0 + mass_sign * u.link_mass_percent / 100.0;
        const double length_scale = 1.0 + length_sign * length_percent / 100.0;
        for (int i = 0; i < 2; ++i) {
          arm.link_mass[i] *= mass_scale;
          arm.inertia_about_com[i] *= mass_scale * length_scale * length_scale;
          arm.link_length[i] *= length_scale;
          arm.com[i] *= length_scale;
        }
        if (length_percent == 0)
          check("link_mass_percent", u.link_mass_percent, arm);
        else
          check("link_length_percent", u.link_length_percent, arm);
      }
}

/// What a scenario needs of the estimators that run on it: a Kalman-type filter's matched or
/// tuned R = σ_v² I must be invertible, and an estimated L_f = |phi_gain| one the LMI resolves.
void validate_scenario_for_estimators(const Config& config, const Scenario& s) {
  using vocabulary::EstimatorId;
  for (EstimatorId id : config.campaign.estimators)
    if (s.measurement_noise == 0 && config.estimator_settings.at(id).inverts_measurement_noise())
      throw InvalidSetting("scenario." + s.name + ".measurement_noise", "0",
                           std::string("a std > 0 while ") + vocabulary::info(id).name +
                               " runs with noise = \"matched\" or \"tuned\" (its R = σ_v² I "
                               "must be invertible)");
  const double a = std::abs(s.phi_gain);
  if (!config.synthesis.L_f && config.campaign.runs(EstimatorId::Hinf) &&
      !(a == 0 || (a >= kMinLipschitz && a <= kMaxLipschitz)))
    throw InvalidSetting("scenario." + s.name + ".phi_gain", setting_text(s.phi_gain),
                         "0 or |phi_gain| within [1e-6, 1e6] with [synthesis] L_f = \"estimate\" "
                         "(L_f = |phi_gain|; below 1e-6 the LMI solver cannot resolve it)");
}

void read_polytope(TomlReader& reader, std::vector<Eigen::Vector2d>& points,
                   std::vector<sim::StateMatrix>& user_vertices) {
  if (reader.has("operating_points")) {
    const auto rows = reader.rows("operating_points", 2);
    points.clear();
    for (const auto& row : rows) points.emplace_back(row[0], row[1]);
  }
  reader.validated([&] { validate_operating_points(points); });
  if (const toml::array* matrices = reader.array("A")) {
    for (std::size_t i = 0; i < matrices->size(); ++i)
      user_vertices.push_back(
          read_matrix4(reader, "A", (*matrices)[i], "vertex " + std::to_string(i + 1)));
    if (user_vertices.size() != points.size())
      reader.fail("A", "expected one 4x4 matrix per operating point (" +
                           std::to_string(points.size()) + ")");
  }
  reader.reject_unknown_keys();
}

void read_synthesis(TomlReader& reader, SynthesisSettings& s) {
  s.formulation = read_choice(reader, "formulation", kFormulationNames, s.formulation);
  s.measurement = read_choice(reader, "measure", kMeasurementNames, s.measurement);
  s.disk = reader.boolean("disk", s.disk);
  s.disk_radius = reader.number("disk_radius", s.disk_radius);
  s.dt = reader.number("dt", s.dt);
  s.alpha = reader.number("alpha", s.alpha);
  if (reader.is_string("L_f")) {
    if (reader.string("L_f", "") != "estimate")
      reader.fail("L_f", "expected a Lipschitz constant >= 0 or 'estimate'");
    s.L_f.reset();
  } else if (reader.has("L_f")) {
    s.L_f = reader.number("L_f");
  }
  if (reader.is_string("L_phi")) {
    if (reader.string("L_phi", "") != "payload")
      reader.fail("L_phi", "expected a bound >= 0 or 'payload'");
    s.L_phi_from_payload = true;
  } else {
    s.L_phi = reader.number("L_phi", s.L_phi);
  }
  s.P_at_least_identity = reader.boolean("P_at_least_identity", s.P_at_least_identity);
  if (reader.has("kappa")) {
    s.kappa = reader.number("kappa");
  }
  s.noise_weight = reader.number("noise_weight", s.noise_weight);
  s.structured = reader.boolean("structured", s.structured);
  if (reader.has("Q")) {
    const auto* node = reader.array("Q");
    s.Q = read_matrix4(reader, "Q", *node, "performance weight");
  }
  reader.reject_unknown_keys();
  reader.validated([&] { s.validate(); });
}

void read_uncertainty(TomlReader& reader, UncertaintyModel& u);

/// A declared tuning table's `noise`: the trials' noise classes, or Gaussian noise.
constexpr NameTable<bool, 2> kTuningNoiseNames{{{{false, "test"}, {true, "gaussian"}}}};

/// [calibration] conditions: "test", "nominal", or a table of [uncertainty]'s keys.
void read_tuning_conditions(TomlReader& reader, const UncertaintyModel& test,
                            TuningConditions& tuning) {
  if (!reader.has("conditions")) return;
  if (reader.is_string("conditions")) {
    tuning = TuningConditions{};
    tuning.kind = read_choice(reader, "conditions", kTuningConditionNames, tuning.kind);
    return;
  }
  const toml::table* table = reader.table("conditions");
  tuning.kind = TuningConditions::Kind::Declared;
  tuning.declared = test;
  TomlReader declared(*table, reader.where() + " conditions");
  tuning.gaussian_noise = read_choice(declared, "noise", kTuningNoiseNames, false);
  read_uncertainty(declared, tuning.declared);
}

void read_noise(TomlReader& reader, NoiseSettings& n) {
  n.process = read_choice(reader, "process", kNoiseClassNames, n.process);
  n.measurement = read_choice(reader, "measurement", kNoiseClassNames, n.measurement);
  n.nu = reader.number("nu", n.nu);
  n.outlier_rate = reader.number("outlier_rate", n.outlier_rate);
  n.outlier_scale = reader.number("outlier_scale", n.outlier_scale);
  n.bound = reader.number("bound", n.bound);
  reader.reject_unknown_keys();
  reader.validated([&] { n.validate(); });
}

void read_calibration(TomlReader& reader, Config& config) {
  CalibrationSettings& c = config.calibration;
  read_tuning_conditions(reader, config.uncertainty, config.tuning);
  c.trials = reader.integer("trials", c.trials);
  c.from = reader.number("from", c.from);
  c.criterion = read_choice(reader, "criterion", kCalibrationCriterionNames, c.criterion);
  c.q_min = reader.number("q_min", c.q_min);
  c.q_max = reader.number("q_max", c.q_max);
  const long long points = reader.integer("q_points", c.q_points);
  if (points < 1 || points > 200) reader.fail("q_points", "expected 1 <= q_points <= 200");
  c.q_points = static_cast<int>(points);
  reader.reject_unknown_keys();
  reader.validated([&] { c.validate(); });
}

void read_uncertainty(TomlReader& reader, UncertaintyModel& u) {
  u.payload = read_choice(reader, "payload", kPayloadNames, u.payload);
  u.payload_min = reader.number("payload_min", u.payload_min);
  u.payload_max = reader.number("payload_max", u.payload_max);
  u.payload_mean = reader.number("payload_mean", u.payload_mean);
  u.payload_std = reader.number("payload_std", u.payload_std);
  u.delta_a_bound = reader.number("delta_a_bound", u.delta_a_bound);
  u.delta_a_time_varying = read_choice(reader, "delta_a", kDeltaAKindNames, u.delta_a_time_varying);
  u.delta_a_frequency = reader.number("delta_a_frequency", u.delta_a_frequency);
  u.link_mass_percent = reader.number("link_mass_percent", u.link_mass_percent);
  u.link_length_percent = reader.number("link_length_percent", u.link_length_percent);
  reader.reject_unknown_keys();
  reader.validated([&] { u.validate(); });
}

void read_simulation(TomlReader& reader, Config& config) {
  config.nlpv_integrator =
      read_choice(reader, "nlpv_integrator", kPlantIntegratorNames, config.nlpv_integrator);
  const std::string multibody =
      reader.string("multibody_integrator", to_string(config.multibody.integrator));
  try {
    config.multibody.integrator = sim::parse_integrator(multibody);
  } catch (const std::invalid_argument&) {
    reader.fail("multibody_integrator", "expected " + sim::integrator_choices());
  }
  config.multibody.accuracy = reader.number("multibody_accuracy", config.multibody.accuracy);
  const long long steps = reader.integer("multibody_steps", config.multibody.steps_per_sample);
  // Checked here as read (beyond int's range it could not be stored), and by
  // validate_simulation() for a Config built in code.
  if (steps < 1 || steps > kMaxMultibodySteps)
    reader.fail("multibody_steps", "expected 1 <= multibody_steps <= 1000 (rk4 steps per sample)");
  config.multibody.steps_per_sample = static_cast<int>(steps);
  config.divergence_threshold = reader.number("divergence_threshold", config.divergence_threshold);
  reader.reject_unknown_keys();
  reader.validated([&] { validate_simulation(config); });
}

sim::State read_state(TomlReader& reader, const std::string& key, const sim::State& fallback) {
  if (!reader.has(key)) return fallback;
  const std::vector<double> values = reader.numbers(key);
  if (values.size() != 4) reader.fail(key, "expected 4 numbers [θ1, θ̇1, θ2, θ̇2]");
  return sim::State(values[0], values[1], values[2], values[3]);
}

Scenario read_scenario(TomlReader& reader, const std::string& name, const UncertaintyModel& test) {
  const std::string base = reader.string("base", "paper-1");
  if (base != "paper-1" && base != "paper-2") reader.fail("base", "expected paper-1 or paper-2");
  Scenario s = paper_scenario(base == "paper-1" ? 1 : 2);
  s.name = name;
  s.duration = reader.number("duration", s.duration);
  s.dt = reader.number("dt", s.dt);
  s.x0 = read_state(reader, "x0", s.x0);
  s.x_hat0 = read_state(reader, "x_hat0", s.x_hat0);
  if (reader.has("B")) {
    const auto rows = reader.rows("B", 0);
    if (rows.size() != 4 || rows[0].size() > static_cast<std::size_t>(sim::kMaxInputs))
      reader.fail("B", "expected 4 rows of m numbers, 1 <= m <= 4");
    s.B = sim::InputMatrix(4, static_cast<Eigen::Index>(rows[0].size()));
    for (int i = 0; i < 4; ++i)
      for (std::size_t j = 0; j < rows[0].size(); ++j)
        s.B(i, static_cast<Eigen::Index>(j)) = rows[i][j];
  }
  s.input_amplitude = reader.number("input_amplitude", s.input_amplitude);
  s.input_frequency = reader.number("input_frequency", s.input_frequency);
  s.input_phase = reader.number("input_phase", s.input_phase);
  s.process_noise = reader.number("process_noise", s.process_noise);
  s.measurement_noise = reader.number("measurement_noise", s.measurement_noise);
  s.phi_gain = reader.number("phi_gain", s.phi_gain);
  s.schedule = read_choice(reader, "rho", kScheduleNames, s.schedule);
  s.rho_offset = reader.number("rho_offset", s.rho_offset);
  s.rho_amplitude = reader.number("rho_amplitude", s.rho_amplitude);
  s.rho_frequency = reader.number("rho_frequency", s.rho_frequency);
  s.input_model = read_choice(reader, "input", kInputModelNames, s.input_model);
  if (reader.has("conditions")) {
    TuningConditions conditions;
    read_tuning_conditions(reader, test, conditions);
    s.conditions = conditions;
  }
  reader.reject_unknown_keys();
  reader.validated([&] { s.validate(); });
  return s;
}

std::vector<std::string> read_names(TomlReader& reader, const std::string& key,
                                    const std::vector<std::string>& fallback,
                                    const std::vector<std::string>& allowed, const char* expected) {
  if (!reader.has(key)) return fallback;
  const toml::array* array = reader.array(key);
  if (!array || array->empty())
    reader.fail(key, std::string("expected a non-empty array of ") + expected);
  std::vector<std::string> names;
  for (const toml::node& node : *array) {
    const auto* text = node.as_string();
    if (!text) reader.fail(key, std::string("expected an array of ") + expected);
    const std::string name = text->get();
    if (!vocabulary::is_valid_name(name))
      reader.fail(key, "'" + vocabulary::printable(name) + "' is not a name (" +
                           vocabulary::name_rule() + ")");
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), name) == allowed.end())
      reader.fail(key, "'" + name + "' is not one of " + expected);
    if (std::find(names.begin(), names.end(), name) != names.end())
      reader.fail(key, "'" + name + "' is listed twice");
    names.push_back(name);
  }
  return names;
}

void read_campaign(TomlReader& reader, CampaignSettings& c) {
  c.name = reader.string("name", c.name);
  const long long seed = reader.integer("seed", static_cast<long long>(c.seed));
  if (seed < 0) reader.fail("seed", "expected an integer >= 0");
  c.seed = static_cast<std::uint64_t>(seed);
  c.trials = reader.integer("trials", c.trials);
  std::vector<std::string> plant_names;
  for (PlantKind p : c.plants) plant_names.push_back(to_string(p));
  plant_names =
      read_names(reader, "plants", plant_names, kPlantNames.names(), kPlantNames.choices().c_str());
  c.plants.clear();
  for (const std::string& name : plant_names) c.plants.push_back(*kPlantNames.find(name));
  c.scenarios = read_names(reader, "scenarios", c.scenarios, {}, "scenario names");
  if (reader.has("measurements")) {
    c.measurements.clear();
    for (const std::string& name : read_names(reader, "measurements", {}, kMeasurementNames.names(),
                                              kMeasurementNames.choices().c_str()))
      c.measurements.push_back(*kMeasurementNames.find(name));
  }
  std::vector<std::string> chosen = vocabulary::names_of(c.estimators);
  chosen =
      read_names(reader, "estimators", chosen, vocabulary::names_of(vocabulary::all_estimators()),
                 vocabulary::estimator_names().c_str());
  c.estimators.clear();
  for (const std::string& name : chosen) c.estimators.push_back(*vocabulary::find_estimator(name));
  c.block_size = reader.integer("block_size", c.block_size);
  reader.reject_unknown_keys();
  reader.validated([&] { c.validate(); });
}

/// One axis of [sweep]: {key, values} or {key, from, to, points, scale}.
SweepAxisSettings read_sweep_axis(TomlReader& reader) {
  SweepAxisSettings axis;
  axis.key = reader.string("key", "");
  if (axis.key.empty())
    reader.fail("key", "expected the swept configuration key, e.g. \"uncertainty.payload_max\"");
  const std::string head = axis.key.substr(0, axis.key.find('.'));
  if (head == "campaign" || head == "sweep")
    reader.fail("key",
                "expected a key outside [campaign] and [sweep] (every point runs the campaign's "
                "trials, cases and seed)");
  const std::string scale = reader.string("scale", "linear");
  if (scale != "linear" && scale != "log") reader.fail("scale", "expected \"linear\" or \"log\"");
  axis.log_scale = scale == "log";
  if (reader.has("values")) {
    if (reader.has("from") || reader.has("to") || reader.has("points"))
      reader.fail("values", "expected either values or from/to/points, not both");
    const toml::array* array = reader.array("values");
    if (!array || array->empty()) reader.fail("values", "expected a non-empty array of numbers");
    axis.integers = std::all_of(array->begin(), array->end(),
                                [](const toml::node& n) { return n.is_integer(); });
    axis.values = reader.numbers("values");
  } else {
    const double from = reader.number("from"), to = reader.number("to");
    const long long points = reader.integer("points", 0);
    if (points < 2 || points > kMaxSweepPoints)
      reader.fail("points", "expected an integer from 2 to " + std::to_string(kMaxSweepPoints));
    if (!(from < to)) reader.fail("to", "expected a value above from");
    if (axis.log_scale && from <= 0) reader.fail("from", "expected a value > 0 on a log scale");
    for (long long i = 0; i < points; ++i) {
      const double f = static_cast<double>(i) / static_cast<double>(points - 1);
      axis.values.push_back(axis.log_scale
                                ? std::exp(std::log(from) + f * (std::log(to) - std::log(from)))
                                : from + f * (to - from));
    }
    // The ends exactly as written.
    axis.values.front() = from;
    axis.values.back() = to;
  }
  for (std::size_t i = 1; i < axis.values.size(); ++i)
    if (!(axis.values[i] > axis.values[i - 1]))
      reader.fail("values", "expected strictly increasing values");
  if (axis.log_scale && axis.values.front() <= 0)
    reader.fail("values", "expected values > 0 on a log scale");
  reader.reject_unknown_keys();
  return axis;
}

void read_sweep(TomlReader& reader, const std::string& name, SweepSettings& sweep) {
  for (const char* axis_name : {"x", "y"}) {
    const toml::table* table = reader.table(axis_name);
    if (!table) {
      if (reader.has(axis_name)) reader.fail(axis_name, "expected a table {key = ..., ...}");
      if (std::string(axis_name) == "x") reader.fail("x", "missing: expected the first axis");
      continue;
    }
    TomlReader axis_reader(*table, name + ": [sweep." + axis_name + "]");
    sweep.axes.push_back(read_sweep_axis(axis_reader));
  }
  reader.reject_unknown_keys();
  if (sweep.axes.size() == 2 && sweep.axes[0].key == sweep.axes[1].key)
    reader.fail("y", "expected a key other than x's");
  if (sweep.points() > kMaxSweepPoints)
    reader.fail(sweep.axes.size() > 1 ? "y" : "x",
                "expected at most " + std::to_string(kMaxSweepPoints) + " points in all");
}

/// The file's table with every axis key of `sweep` set to the point's value.
toml::table with_sweep_point(toml::table root, const SweepSettings& sweep, std::int64_t point,
                             const std::string& name) {
  root.erase("sweep");
  const std::vector<double> values = sweep.point_values(point);
  for (std::size_t a = 0; a < sweep.axes.size(); ++a) {
    const SweepAxisSettings& axis = sweep.axes[a];
    auto fail = [&](const std::string& why) {
      throw InputError(name + ": [sweep." + (a == 0 ? "x" : "y") + "] key = '" + axis.key +
                       "': " + why);
    };
    std::vector<std::string> parts;
    for (std::size_t start = 0;;) {
      const std::size_t dot = axis.key.find('.', start);
      parts.push_back(axis.key.substr(start, dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    auto set = [&](toml::table& table, const std::string& key) {
      if (axis.integers)
        table.insert_or_assign(key, static_cast<std::int64_t>(values[a]));
      else
        table.insert_or_assign(key, values[a]);
    };
    if (parts[0] == "scenario") {
      if (parts.size() != 3) fail("expected scenario.NAME.key");
      toml::table* scenarios = root["scenario"].as_table();
      if (!scenarios) fail("the file has no [scenario.NAME] table to sweep");
      bool any = false;
      for (auto& [scenario_name, body] : *scenarios)
        if (parts[1] == "*" || parts[1] == scenario_name.str())
          if (toml::table* t = body.as_table()) {
            set(*t, parts[2]);
            any = true;
          }
      if (!any)
        fail("expected a [scenario." + parts[1] +
             "] table in the file (the paper's built-in scenarios are swept through a scenario "
             "with base = \"paper-1\" or \"paper-2\")");
    } else {
      if (parts.size() != 2 || parts[0].empty() || parts[1].empty())
        fail("expected table.key or scenario.NAME.key");
      if (!root.contains(parts[0])) root.insert(parts[0], toml::table{});
      toml::table* table = root[parts[0]].as_table();
      if (!table) fail("'" + parts[0] + "' is not a table of the file");
      set(*table, parts[1]);
    }
  }
  return root;
}

void read_metrics(TomlReader& reader, MetricSettings& m) {
  if (reader.has("burn_in"))
    reader.fail("burn_in",
                "renamed: the steady-state window starts at steady_from (s); the "
                "full-horizon RMSE is always kept beside it");
  if (reader.has("steady_from")) m.steady_from = reader.number("steady_from");
  m.convergence_band = reader.number("convergence_band", m.convergence_band);
  m.convergence_floor = reader.number("convergence_floor", m.convergence_floor);
  m.rate_scale = reader.number("rate_scale", m.rate_scale);
  m.convergence_dwell = reader.number("convergence_dwell", m.convergence_dwell);
  m.margin = reader.number("margin", m.margin);
  reader.reject_unknown_keys();
  reader.validated([&] { m.validate(); });
}

}  // namespace

void SynthesisSettings::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& expected) {
    throw InvalidSetting(field, setting_text(value), expected);
  };
  if (!(disk_radius > 0 && disk_radius < 1)) fail("disk_radius", disk_radius, "0 < r·dt < 1");
  if (!(dt > 0 && dt <= 1)) fail("dt", dt, "0 < dt <= 1 s");
  if (!(alpha >= 0)) fail("alpha", alpha, "a decay rate >= 0");
  if (L_f && !(*L_f == 0 || (*L_f >= kMinLipschitz && *L_f <= kMaxLipschitz)))
    fail("L_f", *L_f,
         "0 (a linear system), a Lipschitz constant within [1e-6, 1e6] or 'estimate' (below "
         "1e-6 the S-procedure multiplier grows like 1/L_f and the LMI solver cannot resolve it; "
         "0 is the exact limit)");
  if (!(L_phi >= 0)) fail("L_phi", L_phi, "a bound >= 0");
  if (kappa && !(*kappa > 0)) fail("kappa", *kappa, "a gain bound > 0");
  if (!(noise_weight > 0 && noise_weight <= 1e6))
    fail("noise_weight", noise_weight, "0 < weight <= 1e6");
  if (formulation != synthesis::Formulation::BoundedReal && noise_weight != 1.0)
    fail("noise_weight", noise_weight, "1 with formulation = \"paper\" (it has no noise channel)");
  if (Q.size() > 0) {
    if (Q.rows() != 4 || Q.cols() != 4 || !Q.allFinite())
      throw InvalidSetting("Q", std::to_string(Q.rows()) + "x" + std::to_string(Q.cols()),
                           "a finite 4x4 matrix");
    if ((Q - Q.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, Q.cwiseAbs().maxCoeff()))
      throw InvalidSetting("Q", "an asymmetric matrix", "a symmetric matrix");
    if (Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Q).eigenvalues().minCoeff() <= 0)
      throw InvalidSetting("Q", "an indefinite matrix", "a positive definite matrix");
  }
}

void CampaignSettings::validate() const {
  if (!vocabulary::is_valid_name(name))
    throw InvalidSetting("name", "'" + vocabulary::printable(name) + "'", vocabulary::name_rule());
  for (const std::string& scenario : scenarios)
    if (!vocabulary::is_valid_name(scenario))
      throw InvalidSetting("scenarios", "'" + vocabulary::printable(scenario) + "'",
                           "scenario names of " + vocabulary::name_rule());
  if (trials <= 0 || trials > kMaxTrials)
    throw InvalidSetting("trials", std::to_string(trials),
                         "1 <= trials <= " + std::to_string(kMaxTrials));
  if (block_size < 1 || block_size > 100000)
    throw InvalidSetting("block_size", std::to_string(block_size), "1 <= block_size <= 100000");
  if (plants.empty()) throw InvalidSetting("plants", "[]", "a non-empty list of plants");
  if (scenarios.empty()) throw InvalidSetting("scenarios", "[]", "a non-empty list of scenarios");
  if (estimators.empty())
    throw InvalidSetting("estimators", "[]",
                         "a non-empty list of " + vocabulary::estimator_names());
  for (std::size_t i = 0; i < estimators.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (estimators[i] == estimators[j])
        throw InvalidSetting("estimators", vocabulary::info(estimators[i]).name,
                             "each estimator at most once");
}

void Config::validate() const {
  try {
    arm.validate();
  } catch (const std::invalid_argument& error) {
    // sim::ArmParameters names the field itself ("arm.payload = -1: must be ...").
    throw InputError(error.what());
  }
  validate_part("polytope", [&] { validate_operating_points(operating_points); });
  if (!user_vertices.empty() && user_vertices.size() != operating_points.size())
    throw InvalidSetting(
        "polytope.A", std::to_string(user_vertices.size()) + " matrices",
        "one 4x4 matrix per operating point (" + std::to_string(operating_points.size()) + ")");
  validate_part("campaign", [&] { campaign.validate(); });
  validate_part("metrics", [&] { metrics.validate(); });
  validate_part("synthesis", [&] { synthesis.validate(); });
  for (const EstimatorDescriptor& d : estimator_descriptors())
    if (d.table) validate_part(d.table, [&] { estimator_settings.at(d.id).validate(); });
  validate_part("calibration", [&] { calibration.validate(); });
  const HinfSettings& hinf = settings<HinfSettings>();
  if (hinf.tuning_mode == HinfTuning::Calibrated &&
      synthesis.formulation != synthesis::Formulation::BoundedReal)
    for (double weight : hinf.noise_weights)
      if (weight != 1.0)
        throw InvalidSetting("hinf.noise_weights", setting_text(weight),
                             "only 1 with [synthesis] formulation = \"paper\" (it has no noise "
                             "channel to weigh)");
  validate_part("uncertainty", [&] { uncertainty.validate(); });
  validate_part("noise", [&] { noise.validate(); });
  validate_sampled_arms(*this);
  // Declared tuning conditions sample arms too: each must be one the arm model accepts.
  auto validate_declared = [&](const TuningConditions& conditions, const std::string& where) {
    if (conditions.kind != TuningConditions::Kind::Declared) return;
    validate_part(where, [&] { conditions.declared.validate(); });
    Config tuned = *this;
    tuned.uncertainty = conditions.declared;
    try {
      validate_sampled_arms(tuned);
    } catch (const InvalidSetting& e) {
      throw InvalidSetting(where + "." + e.field.substr(e.field.find('.') + 1), e.value,
                           e.expected);
    }
  };
  validate_declared(tuning, "calibration.conditions");
  for (const Scenario& s : scenarios)
    if (s.conditions) {
      validate_declared(*s.conditions, "scenario." + s.name + ".conditions");
      // One L_phi = "payload" design serves every scenario of a measurement: it covers the
      // campaign's tuning conditions, so a scenario cannot declare others.
      if (synthesis.L_phi_from_payload)
        throw InvalidSetting("scenario." + s.name + ".conditions",
                             conditions_json(*s.conditions).dump(),
                             "no conditions of its own with [synthesis] L_phi = \"payload\" (one "
                             "design covers every scenario: set [calibration] conditions)");
    }
  validate_part("simulation", [&] { validate_simulation(*this); });
  for (const Scenario& s : scenarios) {
    validate_part("scenario." + s.name, [&] { s.validate(); });
    validate_scenario_for_estimators(*this, s);
  }
  for (const std::string& scenario : campaign.scenarios) {
    Scenario found;
    try {
      found = find_scenario(scenario, scenarios);
    } catch (const InvalidSetting& e) {
      throw InvalidSetting("campaign.scenarios", scenario,
                           e.expected + " (a [scenario.NAME] table)");
    }
    if (metrics.steady_from && *metrics.steady_from >= found.duration)
      throw InvalidSetting("metrics.steady_from", setting_text(*metrics.steady_from),
                           "less than scenario " + scenario + "'s duration");
  }
}

void Config::validate_for_trials() const {
  if (operating_points.size() != 2)
    throw InvalidSetting("polytope.operating_points",
                         std::to_string(operating_points.size()) + " points",
                         "exactly 2 points for trials (ρ(t) schedules two vertices)");
  validate_multibody_step(*this);
  for (const std::string& name : campaign.scenarios) {
    const Scenario scenario = find_scenario(name, scenarios);
    if (!same_step(scenario.dt, synthesis.dt)) {
      const auto [dt, design_dt] = setting_texts(scenario.dt, synthesis.dt);
      throw InvalidSetting(
          "scenario." + name + ".dt", dt,
          "the [synthesis] dt = " + design_dt + " the observer gains are certified for");
    }
    // The calibration criterion needs samples after `from` in every case it tunes.
    if (needs_calibration(*this) && !(calibration.from < scenario.duration))
      throw InvalidSetting("calibration.from", setting_text(calibration.from),
                           "a time before the end of scenario " + name + " (" +
                               setting_text(scenario.duration) + " s)");
  }
}

Config default_config() {
  Config config;
  config.operating_points = {Eigen::Vector2d(0, 0), Eigen::Vector2d(kPi / 4, kPi / 4)};
  config.source = "built-in default";
  return config;
}

std::int64_t SweepSettings::points() const {
  std::int64_t n = axes.empty() ? 0 : 1;
  for (const SweepAxisSettings& axis : axes) n *= static_cast<std::int64_t>(axis.values.size());
  return n;
}

std::vector<double> SweepSettings::point_values(std::int64_t point) const {
  std::vector<double> values(axes.size());
  for (std::size_t a = axes.size(); a-- > 0;) {
    const auto n = static_cast<std::int64_t>(axes[a].values.size());
    values[a] = axes[a].values[static_cast<std::size_t>(point % n)];
    point /= n;
  }
  return values;
}

namespace {

Config parse_config_table(const toml::table& root, const std::string& text,
                          const std::string& name);

}  // namespace

Config sweep_point_config(const Config& config, std::int64_t point) {
  const toml::table root =
      with_sweep_point(parse_toml(config.text, config.source), config.sweep, point, config.source);
  const std::vector<double> values = config.sweep.point_values(point);
  std::string at;
  for (std::size_t a = 0; a < values.size(); ++a)
    at += (a ? ", " : "") + config.sweep.axes[a].key + " = " + setting_text(values[a]);
  Config point_config;
  try {
    point_config = parse_config_table(root, config.text, config.source);
  } catch (const InputError& e) {
    throw InputError("sweep point " + std::to_string(point) + " (" + at + "): " + e.what());
  }
  point_config.source =
      config.source + " at sweep point " + std::to_string(point) + " (" + at + ")";
  // A sweep moves the test conditions; declared tuning conditions stay the file's, whose
  // [uncertainty] fills the keys they leave out (read again at the point, they would follow it).
  point_config.tuning = config.tuning;
  for (Scenario& s : point_config.scenarios)
    for (const Scenario& base : config.scenarios)
      if (base.name == s.name) s.conditions = base.conditions;
  return point_config;
}

Config parse_config(const std::string& text, const std::string& name) {
  Config config = parse_config_table(parse_toml(text, name), text, name);
  // Every point is read now, so a value no point accepts is refused before any work.
  for (std::int64_t point = 0; point < config.sweep.points(); ++point)
    sweep_point_config(config, point);
  return config;
}

namespace {

Config parse_config_table(const toml::table& root, const std::string& text,
                          const std::string& name) {
  if (root.empty())
    throw InputError(name +
                     ": the configuration file is empty; expected at least one table "
                     "(see examples/campaign.toml)");
  Config config = default_config();
  config.source = name;
  config.text = text;
  TomlReader top(root, name + ":");
  if (const toml::table* arm = top.table("arm")) {
    TomlReader reader(*arm, name + ": [arm]");
    read_arm(reader, config.arm);
  }
  if (const toml::table* polytope = top.table("polytope")) {
    TomlReader reader(*polytope, name + ": [polytope]");
    read_polytope(reader, config.operating_points, config.user_vertices);
  }
  if (const toml::table* table = top.table("campaign")) {
    TomlReader reader(*table, name + ": [campaign]");
    read_campaign(reader, config.campaign);
  }
  if (const toml::table* table = top.table("metrics")) {
    TomlReader reader(*table, name + ": [metrics]");
    read_metrics(reader, config.metrics);
  }
  if (const toml::table* table = top.table("synthesis")) {
    TomlReader reader(*table, name + ": [synthesis]");
    read_synthesis(reader, config.synthesis);
  }
  for (const EstimatorDescriptor& d : estimator_descriptors())
    if (d.table)
      if (const toml::table* table = top.table(d.table)) {
        TomlReader reader(*table, name + ": [" + d.table + "]");
        config.estimator_settings.at(d.id).read(reader);
      }
  // [uncertainty] first: declared tuning conditions start from it.
  if (const toml::table* table = top.table("uncertainty")) {
    TomlReader reader(*table, name + ": [uncertainty]");
    read_uncertainty(reader, config.uncertainty);
  }
  if (const toml::table* table = top.table("noise")) {
    TomlReader reader(*table, name + ": [noise]");
    read_noise(reader, config.noise);
  }
  if (const toml::table* table = top.table("calibration")) {
    TomlReader reader(*table, name + ": [calibration]");
    read_calibration(reader, config);
  }
  if (const toml::table* table = top.table("simulation")) {
    TomlReader reader(*table, name + ": [simulation]");
    read_simulation(reader, config);
  }
  if (const toml::table* table = top.table("scenario")) {
    TomlReader scenarios(*table, name + ": [scenario]");
    for (const auto& [key, node] : *table) {
      const std::string scenario_name(key.str());
      if (!vocabulary::is_valid_name(scenario_name))
        throw InputError(name + ": [scenario." + vocabulary::printable(scenario_name) +
                         "]: the scenario name must be " + vocabulary::name_rule());
      if (scenario_name == "paper-1" || scenario_name == "paper-2")
        scenarios.fail(scenario_name, "the paper's scenarios are built in; choose another name");
      const toml::table* body = scenarios.table(scenario_name);
      TomlReader reader(*body, name + ": [scenario." + scenario_name + "]");
      config.scenarios.push_back(read_scenario(reader, scenario_name, config.uncertainty));
    }
  }
  if (const toml::table* table = top.table("sweep")) {
    TomlReader reader(*table, name + ": [sweep]");
    read_sweep(reader, name, config.sweep);
  }
  top.reject_unknown_keys();
  // What no single table can check (references between tables), and a last check of all.
  try {
    config.validate();
  } catch (const InvalidSetting& e) {
    // "scenario.NAME.key" and "table.key" name the file's [scenario.NAME] / [table] and key.
    const std::size_t last = e.field.rfind('.');
    const std::string table = last == std::string::npos ? "" : e.field.substr(0, last);
    const std::string key = last == std::string::npos ? e.field : e.field.substr(last + 1);
    throw InputError(name + ": [" + table + "] " + key + " = " + e.value + ": expected " +
                     e.expected);
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  }
  return config;
}

}  // namespace

Config load_config(const std::string& path) {
  return parse_config(read_text_file(path, "configuration file"), path);
}

}  // namespace hinfmc::study

namespace hinfmc::study {

namespace {

nlohmann::json state_json(const sim::State& x) {
  return {x[0], x[1], x[2], x[3]};
}

nlohmann::json scenario_json(const Scenario& s) {
  nlohmann::json B = nlohmann::json::array();
  for (Eigen::Index i = 0; i < s.B.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < s.B.cols(); ++j) row.push_back(s.B(i, j));
    B.push_back(row);
  }
  const char* schedule = kScheduleNames.name(s.schedule);
  return {{"name", s.name},
          {"duration", s.duration},
          {"dt", s.dt},
          {"x0", state_json(s.x0)},
          {"x_hat0", state_json(s.x_hat0)},
          {"B", B},
          {"input_amplitude", s.input_amplitude},
          {"input_frequency", s.input_frequency},
          {"input_phase", s.input_phase},
          {"process_noise", s.process_noise},
          {"measurement_noise", s.measurement_noise},
          {"phi_gain", s.phi_gain},
          {"rho", schedule},
          {"rho_offset", s.rho_offset},
          {"rho_amplitude", s.rho_amplitude},
          {"rho_frequency", s.rho_frequency},
          {"input", kInputModelNames.name(s.input_model)},
          {"conditions", s.conditions ? conditions_json(*s.conditions) : "calibration"}};
}

nlohmann::json noise_json(const NoiseSettings& n) {
  return {{"process", kNoiseClassNames.name(n.process)},
          {"measurement", kNoiseClassNames.name(n.measurement)},
          {"nu", n.nu},
          {"outlier_rate", n.outlier_rate},
          {"outlier_scale", n.outlier_scale},
          {"bound", n.bound}};
}

nlohmann::json uncertainty_json(const UncertaintyModel& u) {
  return {{"payload", kPayloadNames.name(u.payload)},
          {"payload_min", u.payload_min},
          {"payload_max", u.payload_max},
          {"payload_mean", u.payload_mean},
          {"payload_std", u.payload_std},
          {"delta_a_bound", u.delta_a_bound},
          {"delta_a", kDeltaAKindNames.name(u.delta_a_time_varying)},
          {"delta_a_frequency", u.delta_a_frequency},
          {"link_mass_percent", u.link_mass_percent},
          {"link_length_percent", u.link_length_percent}};
}

nlohmann::json conditions_json(const TuningConditions& tuning) {
  if (tuning.kind != TuningConditions::Kind::Declared)
    return kTuningConditionNames.name(tuning.kind);
  nlohmann::json declared = uncertainty_json(tuning.declared);
  declared["noise"] = kTuningNoiseNames.name(tuning.gaussian_noise);
  return declared;
}

}  // namespace

nlohmann::json to_json(const TuningConditions& tuning) {
  return conditions_json(tuning);
}

nlohmann::json to_json(const Config& config) {
  nlohmann::json j;
  const sim::ArmParameters& a = config.arm;
  j["arm"] = {{"link_mass", a.link_mass},
              {"link_length", a.link_length},
              {"com", a.com},
              {"inertia_about_com", a.inertia_about_com},
              {"friction", a.friction},
              {"payload", a.payload},
              {"gravity", a.gravity}};
  nlohmann::json points = nlohmann::json::array();
  for (const Eigen::Vector2d& q : config.operating_points) points.push_back({q[0], q[1]});
  nlohmann::json vertices = nlohmann::json::array();
  for (const sim::StateMatrix& A : config.user_vertices) {
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({A(r, 0), A(r, 1), A(r, 2), A(r, 3)});
    vertices.push_back(rows);
  }
  j["polytope"] = {{"operating_points", points}, {"A", vertices}};
  const CampaignSettings& c = config.campaign;
  std::vector<std::string> plants;
  for (PlantKind p : c.plants) plants.push_back(to_string(p));
  j["campaign"] = {{"name", c.name},
                   {"seed", c.seed},
                   {"trials", c.trials},
                   {"plants", plants},
                   {"scenarios", c.scenarios},
                   {"measurements",
                    [&] {
                      std::vector<std::string> names;
                      for (Measurement m : config.campaign_measurements())
                        names.push_back(to_string(m));
                      return names;
                    }()},
                   {"estimators", vocabulary::names_of(c.estimators)},
                   {"block_size", c.block_size}};
  j["metrics"] = {{"steady_from", config.metrics.steady_from
                                      ? nlohmann::json(*config.metrics.steady_from)
                                      : nlohmann::json("default: 1 s, or T/2 below 2 s")},
                  {"convergence_band", config.metrics.convergence_band},
                  {"convergence_floor", config.metrics.convergence_floor},
                  {"rate_scale", config.metrics.rate_scale},
                  {"convergence_dwell", config.metrics.convergence_dwell},
                  {"margin", config.metrics.margin}};
  const SynthesisSettings& s = config.synthesis;
  j["synthesis"] = {
      {"formulation", kFormulationNames.name(s.formulation)},
      {"measure", to_string(s.measurement)},
      {"disk", s.disk},
      {"disk_radius", s.disk_radius},
      {"dt", s.dt},
      {"alpha", s.alpha},
      {"L_f", s.L_f ? nlohmann::json(*s.L_f) : nlohmann::json("estimate")},
      {"L_phi", s.L_phi_from_payload ? nlohmann::json("payload") : nlohmann::json(s.L_phi)},
      {"P_at_least_identity", s.P_at_least_identity},
      {"kappa", s.kappa ? nlohmann::json(*s.kappa) : nlohmann::json(nullptr)},
      {"noise_weight", s.noise_weight},
      {"structured", s.structured},
      {"Q", s.Q.size() ? nlohmann::json(std::vector<double>(s.Q.data(), s.Q.data() + s.Q.size()))
                       : nlohmann::json(nullptr)}};
  for (const EstimatorDescriptor& d : estimator_descriptors())
    if (d.table) j[d.table] = config.estimator_settings.at(d.id).to_json();
  const CalibrationSettings& cal = config.calibration;
  j["calibration"] = {{"trials", cal.trials},
                      {"from", cal.from},
                      {"criterion", kCalibrationCriterionNames.name(cal.criterion)},
                      {"q_min", cal.q_min},
                      {"q_max", cal.q_max},
                      {"q_points", cal.q_points}};
  j["calibration"]["conditions"] = conditions_json(config.tuning);
  j["uncertainty"] = uncertainty_json(config.uncertainty);
  j["noise"] = noise_json(config.noise);
  j["simulation"] = {{"nlpv_integrator", kPlantIntegratorNames.name(config.nlpv_integrator)},
                     {"multibody_integrator", sim::to_string(config.multibody.integrator)},
                     {"multibody_accuracy", config.multibody.accuracy},
                     {"multibody_steps", config.multibody.steps_per_sample},
                     {"divergence_threshold", config.divergence_threshold}};
  nlohmann::json scenarios = nlohmann::json::object();
  for (const Scenario& scenario : config.scenarios)
    scenarios[scenario.name] = scenario_json(scenario);
  j["scenario"] = scenarios;
  if (config.sweep.active()) {
    nlohmann::json axes = nlohmann::json::array();
    for (const SweepAxisSettings& axis : config.sweep.axes)
      axes.push_back({{"key", axis.key},
                      {"values", axis.values},
                      {"scale", axis.log_scale ? "log" : "linear"}});
    j["sweep"] = axes;
  }
  return j;
}

nlohmann::json comparable_config(nlohmann::json stored) {
  if (!stored.is_object()) return stored;
  if (stored.contains("simulation") && stored["simulation"].is_object() &&
      !stored["simulation"].contains("multibody_steps"))
    stored["simulation"]["multibody_steps"] = 1;
  // Before `prediction` every model-based estimator predicted by forward Euler.
  for (const char* table : {"hinf", "ekf", "ukf"})
    if (stored.contains(table) && stored[table].is_object() &&
        !stored[table].contains("prediction"))
      stored[table]["prediction"] = "euler";
  // Before `q_shape` and `criterion`, a tuned filter's Q_d was one q_d (times the identity or,
  // competing, the plant's acceleration shape), chosen by the summed MSE with a one-step grid
  // extension. A campaign that calibrated anything then would calibrate differently now: its
  // stored value names that, so a resume is refused by name. Where nothing was calibrated the
  // keys change no trial and take today's defaults.
  const auto value_is = [&](const char* table, const char* key, const char* value) {
    return stored.contains(table) && stored[table].is_object() &&
           stored[table].value(key, std::string()) == value;
  };
  for (const char* table : {"ekf", "ukf"})
    if (stored.contains(table) && stored[table].is_object() && !stored[table].contains("q_shape"))
      stored[table]["q_shape"] = value_is(table, "noise", "tuned")
                                     ? "scalar or acceleration (before q_shape)"
                                     : kQShapeNames.name(FilterSettings{}.q_shape);
  const bool calibrated = value_is("ekf", "noise", "tuned") || value_is("ukf", "noise", "tuned") ||
                          value_is("hinf", "tuning", "calibrated");
  if (stored.contains("calibration") && stored["calibration"].is_object() &&
      !stored["calibration"].contains("criterion"))
    stored["calibration"]["criterion"] =
        calibrated ? "sum (before the lattice search)"
                   : kCalibrationCriterionNames.name(CalibrationSettings{}.criterion);
  // Before `conditions`, every calibration tuned on the test conditions.
  if (stored.contains("calibration") && stored["calibration"].is_object() &&
      !stored["calibration"].contains("conditions"))
    stored["calibration"]["conditions"] = kTuningConditionNames.name(TuningConditions::Kind::Test);
  // Before a scenario could declare its tuning conditions, [calibration]'s were every one's.
  if (stored.contains("scenario") && stored["scenario"].is_object())
    for (auto& [name, scenario] : stored["scenario"].items())
      if (scenario.is_object() && !scenario.contains("conditions"))
        scenario["conditions"] = "calibration";
  // An estimator table an earlier hinfmc did not have: its defaults (a campaign that ran the
  // estimator stored its table).
  for (const EstimatorDescriptor& d : estimator_descriptors())
    if (d.table && !stored.contains(d.table)) stored[d.table] = d.defaults()->to_json();
  // Before [noise], every noise was Gaussian.
  if (!stored.contains("noise")) stored["noise"] = noise_json(NoiseSettings{});
  // The margin judges the stored results; it changes no trial, so its default is theirs too.
  if (stored.contains("metrics") && stored["metrics"].is_object() &&
      !stored["metrics"].contains("margin"))
    stored["metrics"]["margin"] = MetricSettings{}.margin;
  return stored;
}

namespace {

void first_difference(const nlohmann::json& there, const nlohmann::json& here,
                      const std::string& path, const std::string& there_name,
                      const std::string& here_name, std::string& found) {
  if (!found.empty() || there == here) return;
  if (there.is_object() && here.is_object()) {
    for (const auto& [key, value] : there.items()) {
      const std::string at = path.empty() ? key : path + "." + key;
      if (!here.contains(key)) {
        found = at + ": " + value.dump() + " in the " + there_name + ", absent in " + here_name;
        return;
      }
      first_difference(value, here[key], at, there_name, here_name, found);
      if (!found.empty()) return;
    }
    for (const auto& [key, value] : here.items())
      if (!there.contains(key)) {
        found = (path.empty() ? key : path + "." + key) + ": absent in the " + there_name + ", " +
                value.dump() + " in " + here_name;
        return;
      }
    return;
  }
  found = (path.empty() ? std::string("the configuration") : path) + ": " + there.dump() +
          " in the " + there_name + ", " + here.dump() + " in " + here_name;
}

}  // namespace

std::string config_difference(const nlohmann::json& there, const nlohmann::json& here,
                              const std::string& there_name, const std::string& here_name) {
  std::string found;
  first_difference(there, here, "", there_name, here_name, found);
  return found;
}

bool needs_calibration(const Config& config) {
  for (vocabulary::EstimatorId id : config.campaign.estimators)
    if (config.estimator_settings.at(id).tuning() != Tuning::None) return true;
  return false;
}

}  // namespace hinfmc::study
