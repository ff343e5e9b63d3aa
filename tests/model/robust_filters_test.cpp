// The robust competitors in a trial: the IMM over payload hypotheses on a plant whose payload
// is one of them, and the adaptive EKF and IMM as every registered estimator runs (through
// their plans, in a batch, equal to their reference classes stepped alongside).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "hinfmc/config/config.hpp"
#include "hinfmc/estimators/imm.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/trial.hpp"

namespace hinfmc::study {
namespace {

using vocabulary::EstimatorId;

/// One nlpv trial of `config`'s scenario torque-1 (C = I) whose payload is fixed at `payload`,
/// with `estimators`; the reference IMM of the setup's plan is stepped on the trial's own
/// measurements, and `each` sees it after every step (t = t_{k+1}).
template <typename Each>
void run_with_reference_imm(const Config& config, double payload, Each&& each) {
  Scenario scenario = find_scenario("torque-1", config.scenarios);
  TrialSetup setup = make_trial_setup(config, scenario, PlantKind::Nlpv, vertices_only(config));
  setup.uncertainty.payload = UncertaintyModel::Payload::Fixed;
  setup.uncertainty.payload_mean = payload;
  setup.uncertainty.delta_a_bound = 0;
  setup.estimators = {EstimatorId::Imm, EstimatorId::Ekf};
  const EstimatorCase c = setup.estimator_case();
  auto imm = setup.plan<ImmPlan>().make_reference(c);
  auto& reference = dynamic_cast<sim::InteractingMultipleModelFilter&>(*imm);
  const double dt = setup.scenario.dt;
  int k = -1;  // the sample before this one
  TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
  run_trial(setup, 1, 0, workspace, [&](const Sample& s) {
    if (k < 0) {
      reference.reset(setup.scenario.x_hat0, s.y);
    } else {
      // The interval [t_k, t_{k+1}] that ends at this sample, timed as the trial times it.
      const double t = k * dt;
      reference.step(sim::IntervalSchedule(setup.scenario.rho(t), setup.scenario.rho(t + dt / 2),
                                           setup.scenario.rho(t + dt)),
                     setup.scenario.input(t), s.y);
    }
    ++k;
    const sim::State* trial_imm = s.estimates[vocabulary::index_of(EstimatorId::Imm)];
    ASSERT_NE(trial_imm, nullptr);
    each(s.t, reference, *trial_imm);
  });
}

Config imm_config(const std::string& imm_table) {
  return parse_config(
      "[campaign]\nestimators = [\"imm\", \"ekf\"]\n[scenario.torque-1]\n"
      "base = \"paper-1\"\ninput = \"torque\"\n[imm]\n" +
          imm_table,
      "imm.toml");
}

// On a plant whose payload is one of the hypotheses, that mode's probability exceeds 0.9
// after 2 s; the probabilities sum to 1 at every step; and the trial's IMM (a batch lane) is
// the reference filter stepped on the same measurements, bit for bit.
TEST(Imm, TheTrueHypothesisWinsItsModeProbabilitiesSumToOneAndTheBatchIsTheReference) {
  const Config config = imm_config("payloads = [0.5, 1.5, 3.0]\n");
  for (std::size_t truth = 0; truth < 3; ++truth) {
    const double payload = std::vector<double>{0.5, 1.5, 3.0}[truth];
    double probability_at_2s = 0;
    int steps = 0;
    run_with_reference_imm(config, payload,
                           [&](double t, const auto& reference, const sim::State& trial_imm) {
                             const Eigen::VectorXd& mu = reference.mode_probabilities();
                             ASSERT_EQ(mu.size(), 3);
                             EXPECT_NEAR(mu.sum(), 1.0, 1e-12) << "t = " << t;
                             EXPECT_GE(mu.minCoeff(), 0.0);
                             ASSERT_EQ(reference.estimate(), trial_imm) << "t = " << t;
                             const double mine = mu[static_cast<Eigen::Index>(truth)];
                             if (t >= 2.0 && probability_at_2s == 0) probability_at_2s = mine;
                             if (t >= 2.0) {
                               EXPECT_GT(mine, 0.9) << "t = " << t;
                             }
                             ++steps;
                           });
    EXPECT_EQ(steps, 1001);
    std::printf("payload %.1f kg: its mode's probability at t = 2 s is %.6f\n", payload,
                probability_at_2s);
  }
}

// The default hypotheses span the tuning conditions' payload range: `modes` evenly spaced.
TEST(Imm, DefaultHypothesesSpanTheTuningConditionsPayloadRange) {
  const Config config = parse_config(
      "[uncertainty]\npayload_min = 0.2\npayload_max = 2.0\n[imm]\nmodes = 4\n"
      "[calibration]\nconditions = { payload_min = 0.0, payload_max = 3.0 }\n",
      "imm.toml");
  const TrialSetup setup =
      make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, vertices_only(config));
  EXPECT_EQ(setup.plan<ImmPlan>().hypotheses(setup.estimator_case()),
            (std::vector<double>{0.0, 1.0, 2.0, 3.0}));
  // A hypothesis at the nominal payload carries the nominal vertices bit for bit; another
  // payload moves them.
  const EstimatorCase c = setup.estimator_case();
  EXPECT_EQ(c.model_at_payload(config.arm.payload).A1, c.model.A1);
  EXPECT_NE(c.model_at_payload(2.0).A1, c.model.A1);
}

}  // namespace
}  // namespace hinfmc::study
