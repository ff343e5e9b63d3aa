// The configuration file: strict, validated, unknown keys rejected, messages name the key.
#include "study/config.hpp"

#include <gtest/gtest.h>

#include "study/errors.hpp"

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
