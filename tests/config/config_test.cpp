// The configuration file: strict, validated, unknown keys rejected, messages name the key.
#include "hinfmc/config/config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/sim/arm_closed_form.hpp"

namespace hinfmc::study {
namespace {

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
            "test.toml: [arm] payload = -1: must be a finite mass >= 0 kg");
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
  EXPECT_EQ(config.ekf.variant, EkfVariant::Discrete);
  EXPECT_EQ(config.ekf.filter.noise, NoiseModel::Tuned);
  EXPECT_EQ(config.ukf.alpha, 1e-3);
  EXPECT_EQ(config.calibration.q_grid().size(), 17u);
  EXPECT_DOUBLE_EQ(config.calibration.q_grid()[16], 1e-2);
  EXPECT_EQ(config.campaign.estimators.size(), 4u);
  ASSERT_EQ(config.scenarios.size(), 1u);
  EXPECT_EQ(config.scenarios[0].schedule, ScheduleKind::Measured);
  EXPECT_EQ(config.metrics.steady_from.value_or(-1), 0.5);
}

TEST(Config, EstimatorTablesParseValidateAndDefaultThePaperVariantToThePapersNoise) {
  const Config paper = parse_config("[ekf]\nvariant = \"paper\"\n", "t.toml");
  EXPECT_EQ(paper.ekf.filter.noise, NoiseModel::Paper);  // §3.5 as printed: q = r = 0.005
  const Config discrete = parse_config("[ekf]\nnoise = \"tuned\"\n", "t.toml");
  EXPECT_EQ(discrete.ekf.variant, EkfVariant::Discrete);
  EXPECT_EQ(discrete.ekf.filter.noise, NoiseModel::Tuned);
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
  c.hinf.tuning = HinfTuning::Calibrated;
  c.synthesis.formulation = synthesis::Formulation::Paper;
  try {
    c.validate();
    ADD_FAILURE() << "accepted";
  } catch (const InvalidSetting& error) {
    EXPECT_EQ(error.field, "hinf.noise_weights");
  }
  // The calibration criterion's window must lie inside every scenario it tunes.
  c = default_config();
  c.ekf.filter.noise = NoiseModel::Tuned;
  c.calibration.from = 10.0;
  try {
    c.validate_for_trials();
    ADD_FAILURE() << "accepted";
  } catch (const InvalidSetting& error) {
    EXPECT_EQ(error.field, "calibration.from");
  }
  c.ekf.filter.noise = NoiseModel::Matched;  // nothing tuned: the window does not matter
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
  c.ekf.filter.q = 0;
  EXPECT_EQ(field_of(c), "ekf.q");
  c = default_config();
  c.ukf.alpha = 2;
  EXPECT_EQ(field_of(c), "ukf.alpha");
  c = default_config();
  c.hinf.disk_radii = {};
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

TEST(Config, MissingFileIsAnInputError) {
  EXPECT_THROW(load_config("/nonexistent/arm.toml"), InputError);
}

}  // namespace
}  // namespace hinfmc::study
