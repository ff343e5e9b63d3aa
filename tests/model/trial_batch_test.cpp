// Batches of trials (issue #15): a trial run alone equals the same trial in any lane of any
// batch, bit for bit, for every estimator, schedule and uncertainty model; a lane whose
// plant fails fails alone; and a batch of noise streams draws what each stream draws alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "hinfmc/config/config.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
#include "hinfmc/estimators/ukf.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/random_stream.hpp"
#include "hinfmc/model/trial.hpp"

namespace hinfmc::study {
namespace {

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/// Every number a trial reports, compared bit for bit; `where` names the first difference.
bool same_result(const TrialResult& a, const TrialResult& b, std::string& where) {
  auto check = [&](double x, double y, const std::string& what) {
    if (same_bits(x, y)) return true;
    where = what;
    return false;
  };
  if (a.seed != b.seed || a.index != b.index || a.samples != b.samples || a.covered != b.covered ||
      a.outcomes.size() != b.outcomes.size()) {
    where = "identity";
    return false;
  }
  if (!check(a.payload, b.payload, "payload") || !check(a.delta_a_norm, b.delta_a_norm, "dA") ||
      !check(a.uncertainty_norm, b.uncertainty_norm, "uncertainty") ||
      !check(a.l2_gain, b.l2_gain, "l2_gain"))
    return false;
  for (std::size_t i = 0; i < a.outcomes.size(); ++i) {
    const EstimatorOutcome &x = a.outcomes[i], &y = b.outcomes[i];
    if (x.estimator != y.estimator || x.diverged != y.diverged ||
        !check(x.diverged_at, y.diverged_at, "diverged_at"))
      return false;
    for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
      for (std::size_t j = 0; j < sim::kStates; ++j)
        if (!check(x.metrics[m.id][j], y.metrics[m.id][j],
                   "estimator " + std::to_string(i) + " metric " + m.name + " x" +
                       std::to_string(j + 1)))
          return false;
  }
  return true;
}

struct Case {
  const char* name;
  TrialSetup setup;
};

std::vector<Case> cases() {
  Config config = default_config();
  const DesignedObserver full = design_observer(config, Measurement::Full, 0.5);
  const DesignedObserver angles = design_observer(config, Measurement::Angles, 0.5);
  std::vector<Case> out;
  out.push_back({"paper-1 full", make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, full,
                                                  Measurement::Full)});
  out.push_back({"paper-2 angles", make_trial_setup(config, paper_scenario(2), PlantKind::Nlpv,
                                                    angles, Measurement::Angles)});
  Case paper_ekf{
      "paper EKF, Euler plant, time-varying dA",
      make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, angles, Measurement::Angles)};
  paper_ekf.setup.plan<EkfPlan>().variant = EkfVariant::Paper;
  paper_ekf.setup.plan<EkfPlan>().paper.q = 2.5e-7;  // the Euler matched Q_d = 2.5e-9, over Δt
  paper_ekf.setup.nlpv_integrator = sim::PlantIntegrator::Euler;
  paper_ekf.setup.uncertainty.delta_a_time_varying = true;
  paper_ekf.setup.uncertainty.link_length_percent = 5;
  out.push_back(std::move(paper_ekf));
  Case measured{
      "torque input, measured schedule, wrapped angles",
      make_trial_setup(config, paper_scenario(2), PlantKind::Nlpv, full, Measurement::Full)};
  measured.setup.scenario.schedule = ScheduleKind::Measured;
  measured.setup.scenario.input_model = sim::InputModel::Torque;
  measured.setup.plan<EkfPlan>().options.wrap_angles = true;
  measured.setup.plan<UkfPlan>().options.filter.wrap_angles = true;
  measured.setup.uncertainty.payload = UncertaintyModel::Payload::TruncatedNormal;
  out.push_back(std::move(measured));
  for (Case& c : out) c.setup.scenario.duration = 3.0;
  return out;
}

TEST(TrialBatch, ATrialAloneEqualsItselfInEveryLaneOfAnyBatch) {
  for (const Case& c : cases()) {
    TrialWorkspace workspace{sim::Arm(c.setup.nominal_arm)};
    const std::uint64_t seed = 2026;
    std::vector<TrialResult> alone;
    for (std::uint64_t index = 0; index < 6; ++index)
      alone.push_back(run_trial(c.setup, seed, index, workspace));
    // Each trial in each lane position: batches of 4 rotated, then a short batch of 2 and
    // batches in which a trial sits beside copies of itself and of others.
    const std::vector<std::vector<std::uint64_t>> batches = {
        {0, 1, 2, 3}, {3, 0, 1, 2}, {2, 3, 0, 1}, {1, 2, 3, 0}, {4, 5}, {5, 5, 4, 0, 1}};
    for (const auto& batch : batches) {
      const std::vector<BatchTrial> trials = run_trial_batch(c.setup, seed, batch, workspace);
      ASSERT_EQ(trials.size(), batch.size());
      for (std::size_t lane = 0; lane < batch.size(); ++lane) {
        ASSERT_FALSE(trials[lane].failed()) << c.name << ": " << trials[lane].plant_failure;
        std::string where;
        EXPECT_TRUE(same_result(trials[lane].result, alone[batch[lane]], where))
            << c.name << ": trial " << batch[lane] << " in position " << lane << " differs ("
            << where << ")";
      }
    }
  }
}

TEST(TrialBatch, ALaneWhosePlantLeavesTheEnvelopeFailsAloneWithTheLoneTrialsReason) {
  // A ΔA bound far beyond the certified one: some trials' plants blow up within the horizon.
  Config config = default_config();
  const DesignedObserver observer = design_observer(config, Measurement::Full, 0.5);
  TrialSetup setup =
      make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, observer, Measurement::Full);
  setup.uncertainty.delta_a_bound = 30;
  setup.divergence_threshold = 50;
  TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
  std::vector<std::uint64_t> indices;
  for (std::uint64_t i = 0; i < 8; ++i) indices.push_back(i);
  const std::vector<BatchTrial> trials = run_trial_batch(setup, 9, indices, workspace);
  int failed = 0;
  for (std::uint64_t i = 0; i < indices.size(); ++i) {
    const BatchTrial& trial = trials[i];
    failed += trial.failed();
    try {
      const TrialResult alone = run_trial(setup, 9, i, workspace);
      ASSERT_FALSE(trial.failed()) << "trial " << i << ": " << trial.plant_failure;
      std::string where;
      EXPECT_TRUE(same_result(trial.result, alone, where)) << "trial " << i << " (" << where << ")";
    } catch (const PlantLeftEnvelope& error) {
      EXPECT_EQ(trial.plant_failure, error.what()) << "trial " << i;
    }
  }
  std::printf("%d of 8 trials' plants left the envelope\n", failed);
  EXPECT_GT(failed, 0);
  EXPECT_LT(failed, 8);
}

TEST(NormalLanes, EachLaneDrawsExactlyWhatItsStreamDrawsAlone) {
  const std::array<std::uint64_t, sim::kLaneWidth> trials = {7, 3, 7, 1000000};
  NormalLanes lanes(42, trials, Stream::ProcessNoise);
  std::vector<RandomStream> alone;
  for (std::uint64_t t : trials) alone.emplace_back(42, t, Stream::ProcessNoise);
  for (int n = 0; n < 10001; ++n) {
    const sim::Lanes z = lanes.next();
    for (int l = 0; l < sim::kLaneWidth; ++l)
      ASSERT_TRUE(same_bits(z[l], alone[static_cast<std::size_t>(l)].normal()))
          << "draw " << n << ", lane " << l;
  }
}

// Calibration's plant replay (PlantRecording): a batch run once to record the plant's states
// and then replayed with fresh estimators gives every trial's numbers bit for bit as a run
// that steps the plant — on every batch case above (nlpv, 1 to 4 lanes), on the multibody arm,
// and for a trial whose plant leaves its envelope.
TEST(PlantReplay, AReplayedBatchEqualsASimulatedOneBitForBit) {
  std::vector<Case> all = cases();
  Config config = default_config();
  all.push_back({"multibody", make_trial_setup(config, paper_scenario(1), PlantKind::Multibody,
                                               design_observer(config, Measurement::Full, 0.5))});
  Case leaving{"plant leaves the envelope", all.front().setup};
  leaving.setup.divergence_threshold = 0.5;  // the arm swings past it within the horizon
  all.push_back(std::move(leaving));
  const auto build = [](const TrialSetup& setup) {
    std::vector<std::unique_ptr<sim::BatchEstimator>> estimators;
    for (vocabulary::EstimatorId id : setup.estimators)
      estimators.push_back(make_estimator(setup, id));
    return estimators;
  };
  int compared = 0, failures = 0;
  for (const Case& c : all) {
    const bool multibody = c.setup.plant == PlantKind::Multibody;
    const std::vector<std::vector<std::uint64_t>> batches =
        multibody ? std::vector<std::vector<std::uint64_t>>{{5}}
                  : std::vector<std::vector<std::uint64_t>>{{3}, {0, 1, 2}, {4, 5, 6, 7}};
    for (const std::vector<std::uint64_t>& indices : batches) {
      TrialWorkspace workspace{sim::Arm(c.setup.nominal_arm)};
      const auto simulated = run_trials_with(c.setup, 9, indices, workspace, build(c.setup));
      PlantRecording recording;
      const auto recorded =
          run_trials_with(c.setup, 9, indices, workspace, build(c.setup), &recording);
      ASSERT_TRUE(recording.complete) << c.name;
      ASSERT_FALSE(recording.states.empty()) << c.name;
      const auto replayed =
          run_trials_with(c.setup, 9, indices, workspace, build(c.setup), &recording);
      ASSERT_EQ(simulated.size(), indices.size());
      for (std::size_t i = 0; i < indices.size(); ++i) {
        for (const auto* other : {&recorded, &replayed}) {
          const BatchTrial& a = simulated[i];
          const BatchTrial& b = (*other)[i];
          EXPECT_EQ(a.plant_failure, b.plant_failure) << c.name;
          failures += a.failed();
          std::string where;
          if (!a.failed()) {
            EXPECT_TRUE(same_result(a.result, b.result, where)) << c.name << ": " << where;
          }
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(failures, 0) << "no case exercised a plant failure";
  std::printf("%d trials replayed bit for bit, %d of them plant failures\n", compared,
              failures / 2);
}

}  // namespace
}  // namespace hinfmc::study
