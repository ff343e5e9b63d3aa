// Every registered estimator (estimators/registry.hpp), through its descriptor only: its
// settings read back what they write, refuse an unknown key, copy as values; its plan's
// batch kernel follows its reference class; a tuned plan's candidates span the grid. An
// estimator added to the registry is tested here without a line of this file changing.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/estimators/registry.hpp"
#include "tests/support/batch_agreement.hpp"

namespace hinfmc::study {
namespace {

using vocabulary::EstimatorId;

std::string name_of(const EstimatorDescriptor& d) {
  return vocabulary::info(d.id).name;
}

/// A TOML value for a JSON one of a settings table (numbers, strings, booleans, lists).
std::string toml_value(const nlohmann::json& value) {
  if (value.is_array()) {
    std::string out = "[";
    for (const nlohmann::json& item : value) out += (out.size() > 1 ? ", " : "") + toml_value(item);
    return out + "]";
  }
  if (value.is_number_float()) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", value.get<double>());
    std::string out = text;
    if (out.find_first_of(".en") == std::string::npos) out += ".0";
    return out;
  }
  return value.dump();
}

TEST(EstimatorRegistry, HoldsEveryVocabularyEstimatorOnceInItsOrder) {
  const auto& descriptors = estimator_descriptors();
  ASSERT_EQ(descriptors.size(), vocabulary::kEstimators.size());
  for (std::size_t i = 0; i < descriptors.size(); ++i) {
    EXPECT_EQ(descriptors[i].id, vocabulary::kEstimators[i].id);
    EXPECT_EQ(&descriptor(descriptors[i].id), &descriptors[i]);
    if (descriptors[i].table) {
      EXPECT_STREQ(descriptors[i].table, vocabulary::kEstimators[i].name);
    }
  }
}

// Each table written from non-default settings reads back as the same settings: the file
// of a stored campaign means what it said.
TEST(EstimatorRegistry, EverySettingsTableReadsBackWhatItWrites) {
  for (const EstimatorDescriptor& d : estimator_descriptors()) {
    if (!d.table) continue;
    nlohmann::json written = d.defaults()->to_json();
    // Every number moved off its default, within what validate() accepts.
    for (auto& [key, value] : written.items())
      if (value.is_number_float()) value = value.get<double>() * 0.75;
    std::string text = std::string("[") + d.table + "]\n";
    for (const auto& [key, value] : written.items()) text += key + " = " + toml_value(value) + "\n";
    const Config config = parse_config(text, "t.toml");
    EXPECT_EQ(to_json(config)[d.table], written) << text;
  }
}

TEST(EstimatorRegistry, EverySettingsTableRefusesAnUnknownKeyByName) {
  for (const EstimatorDescriptor& d : estimator_descriptors()) {
    if (!d.table) continue;
    const std::string text = std::string("[") + d.table + "]\nno_such_key = 1\n";
    try {
      parse_config(text, "t.toml");
      ADD_FAILURE() << d.table << " accepted an unknown key";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("[") + d.table + "]"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("no_such_key"), std::string::npos) << e.what();
    }
  }
}

TEST(EstimatorRegistry, SettingsAndPlansCopyAsValues) {
  EstimatorSettingsSet settings = default_estimator_settings();
  EstimatorSettingsSet copy = settings;
  copy.get<EkfSettings>().filter.p0 = 7;
  EXPECT_EQ(settings.get<EkfSettings>().filter.p0, 1.0);
  for (const EstimatorDescriptor& d : estimator_descriptors())
    EXPECT_NE(&settings.at(d.id), &copy.at(d.id)) << name_of(d);
  EstimatorPlanSet plans = resolve_plans(settings, ScenarioNoise{0.01, 5e-3, 3e-3});
  EstimatorPlanSet plans_copy = plans;
  plans_copy.get<EkfPlan>().options.p0 = 7;
  EXPECT_EQ(plans.get<EkfPlan>().options.p0, 1.0);
}

// The plan's two factories build the same estimator: the batch kernel that campaigns run
// and the reference class written from the equations (Eigen, libm) agree on four lanes of
// 1000 steps, for both output patterns. A tuned plan runs its first candidate.
TEST(EstimatorRegistry, EveryPlansBatchKernelFollowsItsReferenceClass) {
  const ScenarioNoise noise{0.01, 5e-3, 3e-3, ProcessNoiseEntry::EveryState};
  for (const sim::OutputMatrix& C : {testing::full(), testing::angles()})
    for (const EstimatorDescriptor& d : estimator_descriptors()) {
      EstimatorCase c;
      c.model = testing::test_model();
      c.C = C;
      c.dt = noise.dt;
      c.L1 = testing::gains(C, 20);
      c.L2 = testing::gains(C, 30);
      // Payload hypotheses (the IMM's modes) that move the vertices, over [0, 2] kg.
      c.model_at_payload = [](double payload) {
        sim::NlpvModel m = testing::test_model();
        m.A1 *= 1 + 0.2 * payload;
        m.A2 *= 1 + 0.1 * payload;
        return m;
      };
      c.payload_lo = 0;
      c.payload_hi = 2;
      for (Tuning tuned : {Tuning::None, Tuning::Candidates}) {
        std::unique_ptr<EstimatorSettings> settings = d.defaults();
        // The adaptive EKF tunes its window (by default), not its noise.
        const bool adaptive = d.id == vocabulary::EstimatorId::AdaptiveEkf;
        if (tuned == Tuning::None && adaptive)
          settings =
              parse_config("[aekf]\nwindow = 50\n", "t.toml").estimator_settings.at(d.id).clone();
        if (tuned == Tuning::Candidates) {
          // Tuned noise, where the estimator has it (every Kalman-type filter does).
          if (!settings->to_json().contains("noise")) continue;
          const std::string text = std::string("[") + d.table + "]\n" +
                                   (adaptive ? "window" : "noise") + " = \"tuned\"\n";
          settings = parse_config(text, "t.toml").estimator_settings.at(d.id).clone();
          ASSERT_EQ(settings->tuning(), Tuning::Candidates) << name_of(d);
        }
        std::unique_ptr<EstimatorPlan> plan = settings->resolve(noise);
        if (settings->tuning() == Tuning::Candidates) {
          std::vector<TuningCandidate> candidates = plan->candidates(CalibrationSettings{});
          ASSERT_FALSE(candidates.empty()) << name_of(d);
          plan = std::move(candidates[candidates.size() / 2].plan);
        }
        const std::string label = name_of(d) + (C.rows() == 4 ? " (full)" : " (angles)") +
                                  (tuned == Tuning::Candidates ? " tuned" : "");
        testing::expect_agreement(
            label.c_str(),
            testing::compare([&] { return plan->make_batch(c); },
                             [&] { return plan->make_reference(c); }, C, 1000),
            1e-12);
      }
    }
}

// A tuned filter's candidates: every q_d of the log grid, for the matched shape where it is
// not the identity and for the identity; only the grid's ends are marked as its edge.
TEST(EstimatorRegistry, ATunedPlansCandidatesSpanTheGridInItsShape) {
  CalibrationSettings calibration;
  calibration.q_points = 5;
  const std::vector<double> grid = calibration.q_grid();
  const double dt = 0.01;
  for (const char* shape : {"scalar", "acceleration", "diagonal"}) {
    const Config config = parse_config(
        std::string("[ekf]\nnoise = \"tuned\"\nq_shape = \"") + shape + "\"\n", "t.toml");
    const auto plan = config.estimator_settings.at(EstimatorId::Ekf)
                          .resolve(ScenarioNoise{dt, 5e-3, 3e-3, ProcessNoiseEntry::EveryState});
    EXPECT_TRUE(std::isnan(dynamic_cast<const EkfPlan&>(*plan).options.noise.q_d));
    const std::vector<TuningCandidate> candidates = plan->candidates(calibration);
    ASSERT_EQ(candidates.size(), grid.size()) << shape;
    const bool diagonal = std::string(shape) == "diagonal";
    EXPECT_EQ(plan->tuning_axes(calibration).size(), diagonal ? 4u : 1u);
    // The shape written out: I, or per joint Δt²a/2, Δt a over Δt², or q per state.
    sim::StateMatrix structure = sim::StateMatrix::Identity();
    if (std::string(shape) == "acceleration") {
      structure.setZero();
      for (int j : {0, 2}) {
        structure(j, j) = dt * dt / 4;
        structure(j, j + 1) = structure(j + 1, j) = dt / 2;
        structure(j + 1, j + 1) = 1;
      }
    }
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const auto& tried = dynamic_cast<const EkfPlan&>(*candidates[i].plan);
      EXPECT_EQ(tried.options.noise.Q_d(), sim::StateMatrix(grid[i] * structure)) << shape;
      EXPECT_EQ(tried.options.noise.r, 9e-6);
      EXPECT_EQ(candidates[i].settings.contains("q_x1"), diagonal);
      // candidate_at() rebuilds the same plan from the candidate's settings alone (what a
      // search off the grid uses), and a diagonal point with unequal entries is that diagonal.
      const auto rebuilt = plan->candidate_at(candidates[i].settings);
      EXPECT_EQ(dynamic_cast<const EkfPlan&>(*rebuilt).options.noise.Q_d(),
                tried.options.noise.Q_d());
      if (!diagonal) continue;
      nlohmann::json point = candidates[i].settings;
      point["q_x4"] = 7.0;
      const sim::StateMatrix Q =
          dynamic_cast<const EkfPlan&>(*plan->candidate_at(point)).options.noise.Q_d();
      EXPECT_EQ(Q(3, 3), 7.0);
      EXPECT_EQ(Q(0, 0), grid[i]);
    }
  }
  // The paper variant's Q is q I: a tuned one is scalar, and another shape is refused.
  const Config paper = parse_config("[ekf]\nvariant = \"paper\"\nnoise = \"tuned\"\n", "t.toml");
  EXPECT_EQ(paper.settings<EkfSettings>().filter.q_shape, QShape::Scalar);
  try {
    parse_config("[ekf]\nvariant = \"paper\"\nnoise = \"tuned\"\nq_shape = \"diagonal\"\n",
                 "t.toml");
    ADD_FAILURE() << "a diagonal Q for the paper variant was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("q_shape"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace hinfmc::study
