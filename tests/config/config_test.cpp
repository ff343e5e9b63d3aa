// The configuration file: strict, validated, unknown keys rejected, messages name the key.
#include "hinfmc/config/config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
#include "hinfmc/estimators/ukf.hpp"
#include "hinfmc/sim/arm.hpp"
#include "hinfmc/sim/arm_closed_form.hpp"
#include "hinfmc/sim/estimators.hpp"
#include "hinfmc/synthesis/synthesize.hpp"

namespace hinfmc::study {
namespace {

/// [uncertainty]'s stored form of `u`, through a configuration that holds it.
nlohmann::json uncertainty_json_of(const UncertaintyModel& u) {
  Config c = default_config();
  c.uncertainty = u;
  return to_json(c)["uncertainty"];
}

std::string message_of(const std::string& text) {
  try {
    parse_config(text, "test.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ExampleFileEqualsBuiltInDefault) {
  const Config file = load_config(std::string(HINFMC_SOURCE_DIR) + "/examples/arm.toml");
  const Config builtin = default_config();
  EXPECT_EQ(file.arm.link_mass, builtin.arm.link_mass);
  EXPECT_EQ(file.arm.link_length, builtin.arm.link_length);
  EXPECT_EQ(file.arm.com, builtin.arm.com);
  EXPECT_EQ(file.arm.inertia_about_com, builtin.arm.inertia_about_com);
  EXPECT_EQ(file.arm.friction, builtin.arm.friction);
  EXPECT_EQ(file.arm.payload, builtin.arm.payload);
  EXPECT_EQ(file.arm.gravity, builtin.arm.gravity);
  ASSERT_EQ(file.operating_points.size(), builtin.operating_points.size());
  for (std::size_t i = 0; i < file.operating_points.size(); ++i)
    EXPECT_EQ(file.operating_points[i], builtin.operating_points[i]);
}

TEST(Config, TheMultibodyStepIsReadAndStored) {
  const Config c = parse_config(
      "[simulation]\nmultibody_integrator = 'rk-merson'\n"
      "multibody_steps = 3\nmultibody_accuracy = 1e-8\n",
      "test.toml");
  EXPECT_EQ(c.multibody.integrator, sim::Integrator::RungeKuttaMerson);
  EXPECT_EQ(c.multibody.steps_per_sample, 3);
  EXPECT_EQ(c.multibody.accuracy, 1e-8);
  EXPECT_EQ(default_config().multibody.integrator, sim::Integrator::RungeKutta4);
  EXPECT_EQ(default_config().multibody.steps_per_sample, 1);
}

TEST(Config, AStiffArmNeedsMoreRk4StepsPerSample) {
  // The default arm runs rk4 at one step per sample; the guard's margin is printed.
  Config c = default_config();
  const sim::ClosedFormArm arm(c.arm);
  double fastest = 0;
  for (const Eigen::Vector2d& q :
       {c.operating_points[0], c.operating_points[1], Eigen::Vector2d(Eigen::Vector2d::Zero())}) {
    const Eigen::Matrix4d A = arm.linearize_at_rest(q).A;
    fastest = std::max(fastest,
                       Eigen::EigenSolver<Eigen::Matrix4d>(A).eigenvalues().cwiseAbs().maxCoeff());
  }
  std::printf("default arm: fastest |lambda| = %.3g /s, h*|lambda| = %.3g at 10 ms\n", fastest,
              0.01 * fastest);
  EXPECT_LT(0.01 * fastest, 0.25);
  EXPECT_NO_THROW(c.validate_for_trials());
  // Heavy friction on the light outer link: a fast mode rk4 at 10 ms would get wrong.
  c.arm.friction = {0.2, 3.0};
  try {
    c.validate_for_trials();
    ADD_FAILURE() << "a stiff arm ran rk4 at one step per sample";
  } catch (const InvalidSetting& error) {
    EXPECT_EQ(error.field, "simulation.multibody_steps");
    EXPECT_NE(error.expected.find("rk4 steps per 0.01 s sample"), std::string::npos)
        << error.expected;
    const int needed = std::stoi(error.expected.substr(std::string("at least ").size()));
    EXPECT_GT(needed, 1);
    c.multibody.steps_per_sample = needed;
    EXPECT_NO_THROW(c.validate_for_trials());
    c.multibody.steps_per_sample = needed - 1;
    EXPECT_THROW(c.validate_for_trials(), InvalidSetting);
  }
  // Simbody's error-controlled integrators step as small as they need; nlpv runs no arm.
  c.multibody.steps_per_sample = 1;
  c.multibody.integrator = sim::Integrator::RungeKuttaMerson;
  EXPECT_NO_THROW(c.validate_for_trials());
  c.multibody.integrator = sim::Integrator::RungeKutta4;
  c.campaign.plants = {PlantKind::Nlpv};
  EXPECT_NO_THROW(c.validate_for_trials());
}

TEST(Config, ReadsValuesAndKeepsDefaultsForAbsentKeys) {
  const Config config = parse_config("[arm]\npayload = 1.25\nlink_mass = [3, 2.5]\n", "t.toml");
  EXPECT_EQ(config.arm.payload, 1.25);
  EXPECT_EQ(config.arm.link_mass[0], 3.0);
  EXPECT_EQ(config.arm.link_mass[1], 2.5);
  EXPECT_EQ(config.arm.gravity, 9.81);
}

TEST(Config, MessagesNameFileTableKeyAndExpectation) {
  EXPECT_EQ(message_of("[arm]\npayload = -1\n"),
            "test.toml: [arm] payload = -1: must be a mass within [0, 100] kg (the range the arm "
            "model is built for)");
  EXPECT_EQ(message_of("[arm]\npayloda = 1\n"), "test.toml: [arm] payloda: unknown key");
  EXPECT_EQ(message_of("[arms]\n"), "test.toml: arms: unknown key");
  EXPECT_EQ(message_of("[arm]\npayload = 'heavy'\n"),
            "test.toml: [arm] payload = 'heavy': expected a number");
  EXPECT_EQ(message_of("[arm]\nlink_mass = [1, 2, 3]\n").find("test.toml: [arm] link_mass"), 0u);
  EXPECT_EQ(message_of("[arm]\ngravity = nan\n"),
            "test.toml: [arm] gravity = nan: expected a finite number");
  EXPECT_EQ(message_of("[polytope]\noperating_points = [[0, 0]]\n")
                .find("test.toml: [polytope] operating_points"),
            0u);
  EXPECT_EQ(message_of("[arm\n").find("test.toml:1:"), 0u);
  EXPECT_EQ(message_of("arm = 3\n"), "test.toml: arm = 3: expected a table");
  // The multibody step: rk4 by default, its steps per sample an integer in 1..1000.
  for (const char* bad : {"0", "1001", "-3", "1.5", "'2'"})
    EXPECT_EQ(message_of(std::string("[simulation]\nmultibody_steps = ") + bad + "\n")
                  .find("test.toml: [simulation] multibody_steps = "),
              0u)
        << bad;
  EXPECT_EQ(message_of("[simulation]\nmultibody_integrator = 'rk5'\n"),
            "test.toml: [simulation] multibody_integrator = 'rk5': expected rk4, rk-merson, rk3, "
            "rk-feldberg or semi-explicit-euler2");
}

TEST(Config, ExampleCampaignFileParsesWithEveryTable) {
  const Config config = load_config(std::string(HINFMC_SOURCE_DIR) + "/examples/campaign.toml");
  EXPECT_EQ(config.campaign.name, "example-robustness");
  EXPECT_EQ(config.campaign.trials, 200);
  EXPECT_EQ(config.campaign.scenarios.size(), 3u);
  EXPECT_EQ(config.uncertainty.payload, UncertaintyModel::Payload::TruncatedNormal);
  EXPECT_TRUE(config.uncertainty.delta_a_time_varying);
  EXPECT_EQ(config.settings<EkfSettings>().variant, EkfVariant::Discrete);
  EXPECT_EQ(config.settings<EkfSettings>().filter.noise, NoiseModel::Tuned);
  EXPECT_EQ(config.settings<UkfSettings>().alpha, 1e-3);
  EXPECT_EQ(config.calibration.q_grid().size(), 17u);
  EXPECT_DOUBLE_EQ(config.calibration.q_grid()[16], 1e-2);
  EXPECT_EQ(config.campaign.estimators.size(), 4u);
  ASSERT_EQ(config.scenarios.size(), 1u);
  EXPECT_EQ(config.scenarios[0].schedule, ScheduleKind::Measured);
  EXPECT_EQ(config.metrics.steady_from.value_or(-1), 0.5);
}

TEST(Config, EstimatorTablesParseValidateAndDefaultThePaperVariantToThePapersNoise) {
  const Config paper = parse_config("[ekf]\nvariant = \"paper\"\n", "t.toml");
  EXPECT_EQ(paper.settings<EkfSettings>().filter.noise,
            NoiseModel::Paper);  // §3.5 as printed: q = r = 0.005
  const Config discrete = parse_config("[ekf]\nnoise = \"tuned\"\n", "t.toml");
  EXPECT_EQ(discrete.settings<EkfSettings>().variant, EkfVariant::Discrete);
  EXPECT_EQ(discrete.settings<EkfSettings>().filter.noise, NoiseModel::Tuned);
  EXPECT_EQ(message_of("[ekf]\nnoise = \"exact\"\n"),
            "test.toml: [ekf] noise = 'exact': expected matched, paper or tuned");
  EXPECT_EQ(message_of("[ukf]\nalpha = 0\n"),
            "test.toml: [ukf] alpha = 0: expected 0 < alpha <= 1");
  EXPECT_EQ(
      message_of("[hinf]\ntuning = \"calibrated\"\nnoise_weights = []\n"),
      "test.toml: [hinf] noise_weights = an array: expected a non-empty list of weights in [1e-6, "
      "1e6]");
  // The paper formulation has no noise channel: a calibrated grid of weights is refused.
  Config c = default_config();
  c.settings<HinfSettings>().tuning_mode = HinfTuning::Calibrated;
  c.synthesis.formulation = synthesis::Formulation::Paper;
  try {
    c.validate();
    ADD_FAILURE() << "accepted";
  } catch (const InvalidSetting& error) {
    EXPECT_EQ(error.field, "hinf.noise_weights");
  }
  // The calibration criterion's window must lie inside every scenario it tunes.
  c = default_config();
  c.settings<EkfSettings>().filter.noise = NoiseModel::Tuned;
  c.calibration.from = 10.0;
  try {
    c.validate_for_trials();
    ADD_FAILURE() << "accepted";
  } catch (const InvalidSetting& error) {
    EXPECT_EQ(error.field, "calibration.from");
  }
  c.settings<EkfSettings>().filter.noise =
      NoiseModel::Matched;  // nothing tuned: the window does not matter
  EXPECT_NO_THROW(c.validate_for_trials());
}

TEST(Config, SettingsBuiltInCodeValidateThemselvesNamingTheField) {
  EXPECT_NO_THROW(default_config().validate());
  auto field_of = [](const Config& config) {
    try {
      config.validate();
    } catch (const InvalidSetting& error) {
      return error.field;
    }
    return std::string("(valid)");
  };
  Config c = default_config();
  c.synthesis.dt = 0;
  EXPECT_EQ(field_of(c), "synthesis.dt");
  c = default_config();
  c.campaign.estimators.clear();
  EXPECT_EQ(field_of(c), "campaign.estimators");
  c = default_config();
  c.campaign.estimators = {vocabulary::EstimatorId::Ekf, vocabulary::EstimatorId::Ekf};
  EXPECT_EQ(field_of(c), "campaign.estimators");
  c = default_config();
  c.campaign.scenarios = {"paper-9"};
  EXPECT_EQ(field_of(c), "campaign.scenarios");
  c = default_config();
  c.uncertainty.payload_max = -1;
  EXPECT_EQ(field_of(c), "uncertainty.payload_max");
  c = default_config();
  c.settings<EkfSettings>().filter.q = 0;
  EXPECT_EQ(field_of(c), "ekf.q");
  c = default_config();
  c.settings<UkfSettings>().alpha = 2;
  EXPECT_EQ(field_of(c), "ukf.alpha");
  c = default_config();
  c.settings<HinfSettings>().disk_radii = {};
  EXPECT_EQ(field_of(c), "hinf.disk_radii");
  c = default_config();
  c.calibration.trials = 0;
  EXPECT_EQ(field_of(c), "calibration.trials");
  c = default_config();
  c.multibody.steps_per_sample = 0;
  EXPECT_EQ(field_of(c), "simulation.multibody_steps");
  c = default_config();
  c.metrics.steady_from = 20;
  EXPECT_EQ(field_of(c), "metrics.steady_from");
  c = default_config();
  c.metrics.convergence_band = 0.5;
  EXPECT_EQ(field_of(c), "metrics.convergence_band");
  c = default_config();
  Scenario fast = paper_scenario(1);
  fast.name = "fast";
  fast.dt = 0.02;
  c.scenarios = {fast};
  c.campaign.scenarios = {"fast"};
  EXPECT_EQ(field_of(c), "(valid)");
  try {
    c.validate_for_trials();
    ADD_FAILURE() << "a scenario dt other than the synthesis dt passed";
  } catch (const InvalidSetting& error) {
    EXPECT_EQ(error.field, "scenario.fast.dt");
  }
  // Through the reader the same check names the file, the table and the key.
  EXPECT_EQ(message_of("[synthesis]\ndt = 0\n"),
            "test.toml: [synthesis] dt = 0: expected 0 < dt <= 1 s");
}

/// A value at a range's edge: `outside` is refused naming `key` (with the range's reason),
/// `inside` parses.
struct RangeEdge {
  const char* outside;
  const char* inside;
  const char* key;     ///< "[table] key" as the message names it
  const char* reason;  ///< a part of the message saying why
};

std::ostream& operator<<(std::ostream& out, const RangeEdge& edge) {
  return out << edge.outside;
}

class ConfigRangeEdge : public ::testing::TestWithParam<RangeEdge> {};

TEST_P(ConfigRangeEdge, JustOutsideIsRefusedNamingTheKeyAndJustInsideParses) {
  const RangeEdge& edge = GetParam();
  const std::string refused = message_of(edge.outside);
  EXPECT_EQ(refused.find(std::string("test.toml: ") + edge.key + " = "), 0u) << refused;
  EXPECT_NE(refused.find(edge.reason), std::string::npos) << refused;
  EXPECT_EQ(message_of(edge.inside), "") << edge.inside;
}

INSTANTIATE_TEST_SUITE_P(
    Arm, ConfigRangeEdge,
    ::testing::Values(
        RangeEdge{"[arm]\nlink_mass = [1e308, 1.5]\n", "[arm]\nlink_mass = [1e3, 1.5]\n",
                  "[arm] link_mass[0]", "within [1e-3, 1e3] kg"},
        RangeEdge{"[arm]\nlink_mass = [2, 9.99e-4]\n", "[arm]\nlink_mass = [2, 1e-3]\n",
                  "[arm] link_mass[1]", "within [1e-3, 1e3] kg"},
        RangeEdge{"[arm]\nlink_length = [100.01, 0.4]\n", "[arm]\nlink_length = [100, 0.4]\n",
                  "[arm] link_length[0]", "within [1e-3, 100] m"},
        RangeEdge{"[arm]\nlink_length = [0.5, 9e-4]\ncom = [0.25, 0]\n",
                  "[arm]\nlink_length = [0.5, 1e-3]\ncom = [0.25, 0]\n", "[arm] link_length[1]",
                  "within [1e-3, 100] m"},
        RangeEdge{"[arm]\ninertia_about_com = [9e-10, 0.02]\n",
                  "[arm]\ninertia_about_com = [1e-9, 0.02]\n", "[arm] inertia_about_com[0]",
                  "within [1e-9, 1e6] kg m^2"},
        RangeEdge{"[arm]\npayload = 1e16\n", "[arm]\npayload = 100\n", "[arm] payload",
                  "within [0, 100] kg"},
        RangeEdge{"[arm]\npayload = 100.001\n", "[arm]\npayload = 0\n", "[arm] payload",
                  "within [0, 100] kg"}));

INSTANTIATE_TEST_SUITE_P(
    Uncertainty, ConfigRangeEdge,
    ::testing::Values(
        RangeEdge{"[uncertainty]\npayload_max = 1e16\n", "[uncertainty]\npayload_max = 100\n",
                  "[uncertainty] payload_max", "arm.payload = 1e+16"},
        RangeEdge{"[uncertainty]\npayload = 'fixed'\npayload_mean = 101\n",
                  "[uncertainty]\npayload = 'fixed'\npayload_mean = 100\n",
                  "[uncertainty] payload_mean", "within [0, 100] kg"},
        RangeEdge{"[arm]\nlink_mass = [1e-3, 1.5]\n[uncertainty]\nlink_mass_percent = 1\n",
                  "[arm]\nlink_mass = [1.0102e-3, 1.5]\n[uncertainty]\nlink_mass_percent = 1\n",
                  "[uncertainty] link_mass_percent", "arm.link_mass[0]"},
        RangeEdge{"[arm]\nlink_length = [100, 0.4]\n[uncertainty]\nlink_length_percent = 1\n",
                  "[arm]\nlink_length = [99, 0.4]\n[uncertainty]\nlink_length_percent = 1\n",
                  "[uncertainty] link_length_percent", "arm.link_length[0]"}));

INSTANTIATE_TEST_SUITE_P(
    Scenario, ConfigRangeEdge,
    ::testing::Values(
        RangeEdge{"[campaign]\nscenarios = ['s']\n[scenario.s]\nmeasurement_noise = 0\n",
                  "[campaign]\nscenarios = ['s']\nestimators = ['hinf', 'direct']\n"
                  "[scenario.s]\nmeasurement_noise = 0\n",
                  "[scenario.s] measurement_noise", "R = σ_v² I must be invertible"},
        RangeEdge{"[campaign]\nscenarios = ['s']\n[ukf]\nnoise = 'tuned'\n[ekf]\nnoise = 'paper'\n"
                  "[scenario.s]\nmeasurement_noise = 0\n",
                  "[campaign]\nscenarios = ['s']\n[ukf]\nnoise = 'paper'\n[ekf]\nnoise = 'paper'\n"
                  "[scenario.s]\nmeasurement_noise = 0\n",
                  "[scenario.s] measurement_noise", "R = σ_v² I must be invertible"},
        RangeEdge{"[scenario.s]\nmeasurement_noise = 9.9e-13\n",
                  "[scenario.s]\nmeasurement_noise = 1e-12\n", "[scenario.s] measurement_noise",
                  "within [1e-12, 1e6]"},
        RangeEdge{"[scenario.s]\nmeasurement_noise = 1.01e6\n",
                  "[scenario.s]\nmeasurement_noise = 1e6\n", "[scenario.s] measurement_noise",
                  "within [1e-12, 1e6]"},
        RangeEdge{"[scenario.s]\nprocess_noise = 1e300\n", "[scenario.s]\nprocess_noise = 1e6\n",
                  "[scenario.s] process_noise", "within [0, 1e6]"},
        RangeEdge{"[scenario.s]\nrho_offset = 2\nrho_amplitude = 3\n",
                  "[scenario.s]\nrho_offset = 1\nrho_amplitude = 0\n", "[scenario.s] rho_offset",
                  "leaves the polytope"},
        RangeEdge{"[scenario.s]\nrho_offset = 0.3\nrho_amplitude = -0.3000001\n",
                  "[scenario.s]\nrho_offset = 0.3\nrho_amplitude = -0.3\n",
                  "[scenario.s] rho_amplitude", "leaves the polytope"},
        RangeEdge{"[scenario.s]\nrho_offset = 0.75\nrho_amplitude = 0.26\n",
                  "[scenario.s]\nrho_offset = 0.75\nrho_amplitude = 0.25\n",
                  "[scenario.s] rho_amplitude", "leaves the polytope"},
        RangeEdge{"[scenario.s]\nrho = 'constant'\nrho_offset = -0.01\n",
                  "[scenario.s]\nrho = 'constant'\nrho_offset = 0\n", "[scenario.s] rho_offset",
                  "leaves the polytope"},
        // "measured" ignores offset and amplitude: ρ is the clamped measured position.
        RangeEdge{"[scenario.s]\nrho_offset = 5\n",
                  "[scenario.s]\nrho = 'measured'\nrho_offset = 5\n", "[scenario.s] rho_offset",
                  "leaves the polytope"},
        RangeEdge{"[scenario.s]\nphi_gain = 9.99e-7\n", "[scenario.s]\nphi_gain = -1e-6\n",
                  "[scenario.s] phi_gain", "L_f = |phi_gain|"},
        RangeEdge{"[scenario.s]\nphi_gain = 1e-300\n",
                  "[synthesis]\nL_f = 0.5\n[scenario.s]\nphi_gain = 1e-300\n",
                  "[scenario.s] phi_gain", "L_f = |phi_gain|"}));

INSTANTIATE_TEST_SUITE_P(
    SynthesisAndCalibration, ConfigRangeEdge,
    ::testing::Values(RangeEdge{"[synthesis]\nL_f = 9.99e-7\n", "[synthesis]\nL_f = 1e-6\n",
                                "[synthesis] L_f", "S-procedure multiplier"},
                      RangeEdge{"[synthesis]\nL_f = 1e-308\n", "[synthesis]\nL_f = 0\n",
                                "[synthesis] L_f", "S-procedure multiplier"},
                      RangeEdge{"[synthesis]\nL_f = 1.01e6\n", "[synthesis]\nL_f = 1e6\n",
                                "[synthesis] L_f", "within [1e-6, 1e6]"},
                      RangeEdge{"[calibration]\nq_min = 5e-324\n", "[calibration]\nq_min = 1e-30\n",
                                "[calibration] q_min", "grid must stay finite"},
                      RangeEdge{"[calibration]\nq_min = 9.9e-31\n",
                                "[calibration]\nq_min = 1e-30\n", "[calibration] q_min",
                                "within [1e-30, 1e10]"},
                      RangeEdge{"[calibration]\nq_max = 1.01e10\n", "[calibration]\nq_max = 1e10\n",
                                "[calibration] q_max", "q_min <= q_max <= 1e10"}));

TEST(Config, ExtremeArmsTheRangesAcceptAreModelledFinitely) {
  // The corners of the arm's ranges: Simbody builds each (no inertia loses its digits) and
  // its linearization at every operating point is finite, with gravity pulling each link
  // back (A(1,0) < 0 at the hanging rest).
  for (const char* arm : {"payload = 100\nlink_mass = [1e-3, 1e-3]\n",
                          "payload = 100\nlink_length = [100, 100]\ncom = [100, 100]\n"
                          "inertia_about_com = [1e-9, 1e-9]\n",
                          "payload = 100\nlink_mass = [1e-3, 1e-3]\nlink_length = [1e-3, 1e-3]\n"
                          "com = [5e-4, 5e-4]\ninertia_about_com = [1e-9, 1e-9]\n",
                          "link_mass = [1e3, 1e3]\nlink_length = [100, 100]\ncom = [50, 50]\n"
                          "inertia_about_com = [1e6, 1e6]\n",
                          "payload = 0\nlink_mass = [1e3, 1e-3]\nlink_length = [1e-3, 100]\n"
                          "com = [0, 100]\n"}) {
    const Config config = parse_config(std::string("[arm]\n") + arm, "test.toml");
    sim::Arm model(config.arm);
    for (const Eigen::Vector2d& q : config.operating_points)
      EXPECT_TRUE(model.linearize(q).A.allFinite()) << arm;
    EXPECT_LT(model.linearize(Eigen::Vector2d::Zero()).A(1, 0), 0) << arm;
  }
}

TEST(Config, TheSmallestAcceptedNoiseKeepsTheKalmanCovarianceFinite) {
  // σ_v = 1e-12 and no process noise, the filters' hardest case: R = 1e-24 I against a
  // covariance that shrinks toward it. 10 s of the Joseph update on the first vertex keep P
  // finite and symmetric positive semidefinite (to rounding), and the estimate finite.
  const Config config =
      parse_config("[scenario.s]\nmeasurement_noise = 1e-12\nprocess_noise = 0\n", "test.toml");
  const Scenario& s = config.scenarios.front();
  const sim::KalmanNoise noise =
      resolve_noise(config.settings<EkfSettings>().filter,
                    scenario_noise(s, ProcessNoiseEntry::EveryState, sim::Prediction::Euler));
  EXPECT_EQ(noise.r, 1e-24);
  sim::Arm arm(config.arm);
  const sim::StateMatrix Phi =
      sim::StateMatrix::Identity() + s.dt * arm.linearize(config.operating_points[0]).A;
  for (const Measurement measurement : {Measurement::Full, Measurement::Angles}) {
    const sim::OutputMatrix C = output_matrix(measurement);
    sim::StateMatrix P = sim::StateMatrix::Identity();
    sim::State x = sim::State::Constant(1);
    for (int k = 0; k < s.steps(); ++k) {
      P = sim::propagate_covariance(P, Phi, noise.Q_d());
      x = Phi * x;
      const sim::Output y = sim::Output::Zero(C.rows());
      sim::joseph_update(x, P, C, noise.r, y);
    }
    EXPECT_TRUE(P.allFinite() && x.allFinite()) << to_string(measurement);
    EXPECT_LE((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-12 * P.cwiseAbs().maxCoeff());
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<sim::StateMatrix>(P).eigenvalues().minCoeff(),
              -1e-12 * P.cwiseAbs().maxCoeff());
  }
}

TEST(Config, TheEdgesOfTheTunedQGridAreFiniteAndIncreasing) {
  const Config config =
      parse_config("[calibration]\nq_min = 1e-30\nq_max = 1e10\nq_points = 200\n", "test.toml");
  const std::vector<double> grid = config.calibration.q_grid();
  ASSERT_EQ(grid.size(), 200u);
  EXPECT_DOUBLE_EQ(grid.front(), 1e-30);
  EXPECT_NEAR(grid.back(), 1e10, 1e-4);
  for (std::size_t i = 1; i < grid.size(); ++i) EXPECT_GT(grid[i], grid[i - 1]) << i;
}

TEST(Config, TheSmallestAcceptedLipschitzConstantIsCertifiedAsZeroIs) {
  // L_f = 1e-6, the range's lower edge, and 0 (the linear limit it tends to) both certify
  // with full and angle measurements, and γ agrees to 1e-4: the refused (0, 1e-6) is the
  // solver's blind spot (its multiplier ε ~ 1/L_f), not a different design.
  for (const Measurement measurement : {Measurement::Full, Measurement::Angles}) {
    double gamma[2];
    for (int k = 0; k < 2; ++k) {
      const Config config =
          parse_config(std::string("[synthesis]\nL_f = ") + (k ? "1e-6" : "0") + "\n", "t.toml");
      sim::Arm arm(config.arm);
      synthesis::SynthesisProblem problem;
      for (const Eigen::Vector2d& q : config.operating_points)
        problem.A.push_back(arm.linearize(q).A);
      problem.C = output_matrix(measurement);
      problem.L_f = *config.synthesis.L_f;
      synthesis::DiskRegion disk;
      disk.dt = config.synthesis.dt;
      disk.r = config.synthesis.disk_radius / config.synthesis.dt;
      problem.disk = disk;
      const synthesis::SynthesisResult result = synthesis::synthesize(problem);
      ASSERT_TRUE(result.certified()) << to_string(measurement) << " L_f = " << problem.L_f;
      gamma[k] = result.gamma;
    }
    EXPECT_NEAR(gamma[1], gamma[0], 1e-4 * gamma[0]) << to_string(measurement);
  }
}

TEST(Config, TuningConditionsAreTheTestsTheNominalModelsOrDeclared) {
  const char* test_conditions =
      "[uncertainty]\npayload_max = 3\ndelta_a_bound = 0.2\nlink_mass_percent = 5\n";
  // Default: tuned on the test conditions, exactly [uncertainty].
  const Config test = parse_config(test_conditions, "t.toml");
  EXPECT_EQ(test.tuning.kind, TuningConditions::Kind::Test);
  EXPECT_EQ(to_json(test)["calibration"]["conditions"], "test");
  EXPECT_EQ(uncertainty_json_of(test.tuning_uncertainty()), to_json(test)["uncertainty"]);
  // Nominal: the arm's own payload, no ΔA, no link perturbation; Gaussian noise.
  const Config nominal = parse_config(std::string(test_conditions) +
                                          "[noise]\nmeasurement = 'outliers'\n"
                                          "[calibration]\nconditions = 'nominal'\n",
                                      "t.toml");
  const UncertaintyModel u = nominal.tuning_uncertainty();
  EXPECT_EQ(u.payload, UncertaintyModel::Payload::Fixed);
  EXPECT_EQ(u.payload_mean, nominal.arm.payload);
  EXPECT_EQ(u.delta_a_bound, 0.0);
  EXPECT_EQ(u.link_mass_percent, 0.0);
  EXPECT_EQ(nominal.uncertainty.payload_max, 3.0);  // the trials still test on [uncertainty]
  EXPECT_EQ(nominal.tuning_noise().measurement, NoiseClass::Gaussian);
  EXPECT_EQ(nominal.noise.measurement, NoiseClass::Outliers);
  // Declared: the table's keys over [uncertainty]'s, the others as [uncertainty] has them.
  const Config declared =
      parse_config(std::string(test_conditions) +
                       "[noise]\nprocess = 'student-t'\n"
                       "[calibration]\nconditions = { payload_max = 1, noise = 'gaussian' }\n",
                   "t.toml");
  EXPECT_EQ(declared.tuning_uncertainty().payload_max, 1.0);
  EXPECT_EQ(declared.tuning_uncertainty().delta_a_bound, 0.2);
  EXPECT_EQ(declared.tuning_noise().process, NoiseClass::Gaussian);
  EXPECT_EQ(to_json(declared)["calibration"]["conditions"]["payload_max"], 1.0);
  EXPECT_EQ(to_json(declared)["calibration"]["conditions"]["noise"], "gaussian");
  const Config same_noise = parse_config(
      "[noise]\nprocess = 'bounded'\n[calibration]\nconditions = { payload_max = 2 }\n", "t.toml");
  EXPECT_EQ(same_noise.tuning_noise().process, NoiseClass::Bounded);
  // Refused by name.
  EXPECT_EQ(message_of("[calibration]\nconditions = 'typical'\n"),
            "test.toml: [calibration] conditions = 'typical': expected test or nominal");
  EXPECT_EQ(message_of("[calibration]\nconditions = { payload_max = -1 }\n")
                .find("test.toml: [calibration] conditions payload_max = -1"),
            0u)
      << message_of("[calibration]\nconditions = { payload_max = -1 }\n");
  EXPECT_EQ(message_of("[calibration]\nconditions = { payloda = 1 }\n"),
            "test.toml: [calibration] conditions payloda: unknown key");
  EXPECT_EQ(message_of("[calibration]\nconditions = { noise = 'cauchy' }\n")
                .find("test.toml: [calibration] conditions noise = 'cauchy': expected"),
            0u);
  // A stored configuration from before the key tuned on the test conditions.
  nlohmann::json stored = to_json(test);
  stored["calibration"].erase("conditions");
  stored.erase("noise");
  EXPECT_EQ(config_difference(comparable_config(stored), to_json(test), "stored", "this run"), "");
}

TEST(Config, AScenarioMayDeclareItsOwnTuningConditions) {
  const Config config = parse_config(
      "[uncertainty]\npayload_max = 2\n[scenario.a]\nbase = 'paper-1'\n"
      "[scenario.b]\nbase = 'paper-1'\nconditions = 'nominal'\n"
      "[scenario.c]\nbase = 'paper-1'\nconditions = { payload_max = 1 }\n",
      "t.toml");
  const Scenario& a = config.scenarios[0];
  const Scenario& b = config.scenarios[1];
  const Scenario& c = config.scenarios[2];
  EXPECT_EQ(config.tuning_of(a).kind, TuningConditions::Kind::Test);
  EXPECT_EQ(config.tuning_of(b).kind, TuningConditions::Kind::Nominal);
  EXPECT_EQ(config.tuning_uncertainty(b).payload, UncertaintyModel::Payload::Fixed);
  EXPECT_EQ(config.tuning_uncertainty(c).payload_max, 1.0);
  EXPECT_EQ(config.tuning_uncertainty(a).payload_max, 2.0);
  const nlohmann::json stored = to_json(config);
  EXPECT_EQ(stored["scenario"]["a"]["conditions"], "calibration");
  EXPECT_EQ(stored["scenario"]["b"]["conditions"], "nominal");
  EXPECT_EQ(stored["scenario"]["c"]["conditions"]["payload_max"], 1.0);
  // One L_phi = "payload" design serves every scenario: a scenario's own conditions are refused.
  EXPECT_EQ(message_of("[synthesis]\nL_phi = 'payload'\n[scenario.b]\nbase = 'paper-1'\n"
                       "conditions = 'nominal'\n")
                .find("test.toml: [scenario.b] conditions = \"nominal\": expected no conditions"),
            0u);
  EXPECT_EQ(message_of("[scenario.b]\nbase = 'paper-1'\nconditions = 'sometimes'\n"),
            "test.toml: [scenario.b] conditions = 'sometimes': expected test or nominal");
  // A stored scenario from before the key had the campaign's conditions.
  nlohmann::json old = stored;
  old["scenario"]["a"].erase("conditions");
  EXPECT_EQ(comparable_config(old)["scenario"]["a"]["conditions"], "calibration");
}

// A sweep moves the test conditions only: declared tuning conditions keep the file's values,
// including the [uncertainty] keys they leave out.
TEST(Config, SweepPointsKeepTheFilesTuningConditions) {
  const Config config = parse_config(
      "[uncertainty]\npayload = 'fixed'\npayload_mean = 0.5\n"
      "[calibration]\nconditions = { delta_a_bound = 0.0 }\n"
      "[scenario.s]\nbase = 'paper-1'\nconditions = { payload_max = 0.7 }\n"
      "[sweep]\nx = { key = 'uncertainty.payload_mean', values = [0.5, 3.0] }\n",
      "t.toml");
  const Config point = sweep_point_config(config, 1);
  EXPECT_EQ(point.uncertainty.payload_mean, 3.0);  // the test moved
  EXPECT_EQ(point.tuning_uncertainty().payload_mean, 0.5);
  EXPECT_EQ(point.tuning_uncertainty().payload, UncertaintyModel::Payload::Fixed);
  ASSERT_EQ(point.scenarios.size(), 1u);
  EXPECT_EQ(point.tuning_uncertainty(point.scenarios[0]).payload_mean, 0.5);
  EXPECT_EQ(point.tuning_uncertainty(point.scenarios[0]).payload_max, 0.7);
}

// The adaptive EKF's tuned window stays within half the scenario's steps, so that it fills.
TEST(Config, TheAdaptiveWindowIsTunedWithinHalfTheScenario) {
  const Config config = parse_config("[aekf]\nwindow = 'tuned'\n", "t.toml");
  Scenario short_scenario = paper_scenario(1);
  short_scenario.duration = 0.5;  // 50 steps
  const auto plan = config.estimator_settings.at(vocabulary::EstimatorId::AdaptiveEkf)
                        .resolve(scenario_noise(short_scenario, ProcessNoiseEntry::EveryState,
                                                sim::Prediction::Rk4));
  const std::vector<TuningAxis> axes = plan->tuning_axes(CalibrationSettings{});
  ASSERT_EQ(axes.size(), 1u);
  EXPECT_EQ(axes[0].highest, 25.0);
  EXPECT_EQ(axes[0].values, (std::vector<double>{8, 16}));
}

TEST(Config, NoiseClassesAreReadValidatedAndStored) {
  const Config config = parse_config(
      "[noise]\nprocess = 'student-t'\nmeasurement = 'outliers'\nnu = 3\noutlier_rate = 0.1\n"
      "outlier_scale = 20\nbound = 2\n",
      "t.toml");
  EXPECT_EQ(config.noise.process, NoiseClass::StudentT);
  EXPECT_EQ(config.noise.measurement, NoiseClass::Outliers);
  EXPECT_EQ(config.noise.nu, 3.0);
  EXPECT_EQ(config.noise.outlier_rate, 0.1);
  EXPECT_EQ(config.noise.outlier_scale, 20.0);
  EXPECT_EQ(config.noise.bound, 2.0);
  EXPECT_EQ(to_json(config)["noise"]["process"], "student-t");
  EXPECT_EQ(to_json(default_config())["noise"]["measurement"], "gaussian");
  EXPECT_EQ(message_of("[noise]\nprocess = 'cauchy'\n"),
            "test.toml: [noise] process = 'cauchy': expected gaussian, student-t, outliers or "
            "bounded");
  for (const char* bad : {"nu = 2", "nu = 1e7", "outlier_rate = 1.5", "outlier_rate = -0.1",
                          "outlier_scale = 0.5", "bound = 0", "bound = -1"})
    EXPECT_EQ(message_of(std::string("[noise]\n") + bad + "\n").find("test.toml: [noise] "), 0u)
        << bad << ": " << message_of(std::string("[noise]\n") + bad + "\n");
  EXPECT_EQ(message_of("[noise]\nvariance = 2\n"), "test.toml: [noise] variance: unknown key");
}

TEST(Config, MissingFileIsAnInputError) {
  EXPECT_THROW(load_config("/nonexistent/arm.toml"), InputError);
}

}  // namespace
}  // namespace hinfmc::study
