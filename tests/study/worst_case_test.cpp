// The worst-case search (issue: robustness curves and the worst case): a known boundary
// maximum found against a grid, Monte Carlo trials replayed bit for bit as starts, the search
// reproducible from its seed, the certificate compared with γ, and the certified region.
#include "hinfmc/study/worst_case.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/study/campaign_runner.hpp"
#include "tests/support/cli_runner.hpp"

namespace hinfmc::study {
namespace {

namespace fs = std::filesystem;
using testing::run_hinfmc;
using testing::slurp;

const char* const kCase =
    "[campaign]\nseed = 5\ntrials = 12\nplants = [\"nlpv\"]\nscenarios = [\"short\"]\n"
    "estimators = [\"hinf\", \"ekf\"]\n[scenario.short]\nbase = \"paper-1\"\nduration = 3.0\n"
    "input = \"torque\"\n";

TrialSetup case_setup(const Config& config) {
  return prepare_cases(config, CaseLabel{}.sweep_point).setups.front();
}

// RMSE monotone in the payload: without ΔA the only model error of an nlpv trial is the
// payload's shift of the vertices, which grows with the payload above the nominal 0.5 kg. A
// grid shows the objective increasing; the search must find the boundary maximum.
TEST(WorstCase, FindsTheBoundaryMaximumOfAMonotoneObjective) {
  const Config config =
      parse_config(std::string(kCase) +
                       "[uncertainty]\npayload_min = 0.5\npayload_max = 2.5\ndelta_a_bound = 0.0\n",
                   "w.toml");
  const TrialSetup setup = case_setup(config);
  TrialWorkspace workspace{sim::Arm(config.arm)};
  WorstCaseSettings settings;
  settings.estimator = vocabulary::EstimatorId::Hinf;
  settings.payload_lo = 0.5;
  settings.payload_hi = 2.5;
  settings.evaluations = 60;
  settings.noise_trial = 3;
  // The independent check: the objective on a grid of payloads.
  double previous = -1, grid_max = 0;
  for (int g = 0; g <= 20; ++g) {
    TrialOverride o;
    o.payload = 0.5 + 0.1 * g;
    o.delta_a = sim::StateMatrix::Zero();
    const double v = worst_case_objective(
        run_trial(setup, config.campaign.seed, settings.noise_trial, workspace, nullptr, &o),
        settings);
    ASSERT_GT(v, previous) << "payload " << *o.payload;  // the premise: monotone on this plant
    previous = v;
    grid_max = std::max(grid_max, v);
  }
  const WorstCaseResult found = search_worst_case(setup, config.campaign.seed, settings, workspace);
  ASSERT_TRUE(found.worst.payload);
  EXPECT_NEAR(*found.worst.payload, 2.5, 1e-3);
  EXPECT_GE(found.value, grid_max * (1 - 1e-6));
  EXPECT_LE(static_cast<std::int64_t>(found.history.size()), settings.evaluations);
  // The replayed trial at the worst parameters gives the same value.
  EXPECT_EQ(worst_case_objective(found.trial, settings), found.value);
}

// Monte Carlo trials as starts replay bit for bit (their sampled payload and ΔA₀ under their
// own noise), so the search is at least as bad as the Monte Carlo maximum; and two searches
// from the same seed are identical evaluation for evaluation.
TEST(WorstCase, StartsReplayTheMonteCarloMaximumAndTheSearchIsReproducible) {
  const Config config = parse_config(kCase, "w.toml");
  const TrialSetup setup = case_setup(config);
  TrialWorkspace workspace{sim::Arm(config.arm)};
  WorstCaseSettings settings;
  settings.estimator = vocabulary::EstimatorId::Ekf;
  std::tie(settings.payload_lo, settings.payload_hi) = payload_range(config.uncertainty);
  settings.delta_a_bound = config.uncertainty.delta_a_bound;
  settings.evaluations = 80;
  double mc_max = -1;
  std::uint64_t mc_trial = 0;
  for (std::uint64_t i = 0; i < 12; ++i) {
    const double v =
        worst_case_objective(run_trial(setup, config.campaign.seed, i, workspace), settings);
    if (v > mc_max) {
      mc_max = v;
      mc_trial = i;
    }
  }
  settings.noise_trial = mc_trial;
  settings.starts.push_back(sampled_override(setup, config.campaign.seed, mc_trial));
  const WorstCaseResult a = search_worst_case(setup, config.campaign.seed, settings, workspace);
  ASSERT_FALSE(a.history.empty());
  EXPECT_EQ(a.history[0].stage, "start");
  EXPECT_EQ(a.history[0].value, mc_max);  // bit for bit
  EXPECT_GE(a.value, mc_max);
  const WorstCaseResult b = search_worst_case(setup, config.campaign.seed, settings, workspace);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i)
    ASSERT_EQ(a.history[i].value, b.history[i].value) << "evaluation " << i;
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(*a.worst.delta_a, *b.worst.delta_a);
}

class WorstCaseCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::scratch_directory("worst"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  fs::path dir_;
};

TEST_F(WorstCaseCli, BeatsTheCampaignsMaximumAndReplaysIdentically) {
  const std::string file = write("c.toml", kCase);
  ASSERT_EQ(run_hinfmc("run " + file + " --out " + path("mc") + " --quiet").exit_code, 0);
  const std::string command = "worst-case " + file +
                              " --estimator ekf --evaluations 60 --campaign " + path("mc") +
                              " --out ";
  const testing::CliRun run = run_hinfmc(command + path("w1"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto out = nlohmann::json::parse(slurp(path("w1/worst_case.json")));
  const double mc_max = out["monte_carlo"]["max"];
  EXPECT_GE(out["worst"]["value"].get<double>(), mc_max);
  EXPECT_EQ(out["worst"]["value"], out["worst"]["replayed_value"]);
  EXPECT_EQ(out["monte_carlo"]["trials"], 12);
  EXPECT_TRUE(out["monte_carlo"]["max_replayed_exactly"]);
  // The maximum recomputed from the export: √Σ_j steady_rmse_j² of the EKF per trial.
  ASSERT_EQ(run_hinfmc("export " + path("mc") + " --csv " + path("mc.csv")).exit_code, 0);
  std::map<long, double> sum;
  std::istringstream csv(slurp(path("mc.csv")));
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::vector<std::string> c;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) c.push_back(cell);
    if (c[10] == "ekf") sum[std::stol(c[0])] += std::pow(std::stod(c[12]), 2);
  }
  double recomputed = 0;
  for (const auto& [trial, s] : sum) recomputed = std::max(recomputed, std::sqrt(s));
  EXPECT_NEAR(mc_max, recomputed, 1e-12 * recomputed);
  // Reproducible from the seed: a second run writes the same history and result.
  ASSERT_EQ(run_hinfmc(command + path("w2")).exit_code, 0);
  EXPECT_EQ(slurp(path("w1/history.csv")), slurp(path("w2/history.csv")));
  EXPECT_EQ(slurp(path("w1/series.csv")), slurp(path("w2/series.csv")));
  EXPECT_TRUE(fs::exists(path("w1/fig/worst_trial.svg")));
  EXPECT_TRUE(fs::exists(path("w1/fig/history.svg")));
  EXPECT_NE(slurp(path("w1/report.md")).find("Monte Carlo maximum"), std::string::npos);
  // A campaign of another configuration would not replay: refused.
  const testing::CliRun other = run_hinfmc(
      "worst-case " + write("d.toml", std::string(kCase) + "[uncertainty]\npayload_max = 2.0\n") +
      " --campaign " + path("mc") + " --out " + path("w3"));
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("another configuration"), std::string::npos) << other.err;
}

// For H∞ with x̂₀ = x₀ inside the certified set, the worst empirical L2 gain found is compared
// with γ: no violation, or the report says so with the trial.
TEST_F(WorstCaseCli, TheWorstL2GainInsideTheCertifiedSetIsComparedWithGamma) {
  const std::string file = write("g.toml", kCase);
  const testing::CliRun run = run_hinfmc("worst-case " + file +
                                         " --objective l2-gain --certified-set --evaluations 80 "
                                         "--out " +
                                         path("g"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto out = nlohmann::json::parse(slurp(path("g/worst_case.json")));
  EXPECT_TRUE(out["certificate"]["applies"]);
  EXPECT_TRUE(out["worst"]["covered"]);
  const double gain = out["worst"]["l2_gain"], gamma = out["certificate"]["gamma"];
  EXPECT_GT(gain, 0);
  EXPECT_EQ(out["certificate"]["violation"], gain > gamma);
  const std::string report = slurp(path("g/report.md"));
  if (gain > gamma)
    EXPECT_NE(report.find("CERTIFICATE VIOLATION"), std::string::npos);
  else
    EXPECT_NE(report.find("stays below the certified γ"), std::string::npos);
  EXPECT_LE(gain, gamma) << "the search found a certificate violation: see " << path("g");
}

// synth --max-lphi: the largest certified L_φ is a boundary — certified there, refused a little
// beyond — and its γ is the one a plain synthesis at that L_φ gives.
TEST_F(WorstCaseCli, MaxLphiIsTheBoundaryOfTheCertifiedRegion) {
  const std::string file = write("p.toml", "[synthesis]\nformulation = \"paper\"\n");
  const testing::CliRun run =
      run_hinfmc("synth --config " + file + " --max-lphi --json " + path("region.json"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto region = nlohmann::json::parse(slurp(path("region.json")));
  ASSERT_TRUE(region["max_L_phi"].is_number()) << region.dump(2);
  const double max_L_phi = region["max_L_phi"];
  Config config = load_config(file);
  config.synthesis.L_phi = max_L_phi;
  const DesignedObserver at = design_observer(config, Measurement::Full, Scenario{}.phi_gain);
  EXPECT_NEAR(at.gamma, region["gamma_at_max"].get<double>(), 1e-9 * at.gamma);
  config.synthesis.L_phi = max_L_phi * 1.01;
  EXPECT_THROW(design_observer(config, Measurement::Full, Scenario{}.phi_gain), SynthesisFailure);
  // The bounded-real LMI does not contain L_φ: the search says so instead of a number.
  const testing::CliRun bounded = run_hinfmc("synth --max-lphi --json " + path("b.json"));
  ASSERT_EQ(bounded.exit_code, 0) << bounded.err;
  const auto b = nlohmann::json::parse(slurp(path("b.json")));
  EXPECT_FALSE(b["depends_on_L_phi"]);
  EXPECT_TRUE(b["max_L_phi"].is_null());
}

}  // namespace
}  // namespace hinfmc::study
