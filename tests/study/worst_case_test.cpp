// The worst-case search (issue: robustness curves and the worst case): a known boundary
// maximum found against a grid, Monte Carlo trials replayed bit for bit as starts, the search
// reproducible from its seed, the certificate compared with γ, and the certified region; the
// study around it: the Monte Carlo ranking and the certificate's verdict.
#include "hinfmc/study/worst_case.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/study/campaign_runner.hpp"
#include "hinfmc/study/worst_case_study.hpp"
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

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Four rows (one per state) of one trial and estimator, with these steady RMSEs.
void add_rows(std::vector<vocabulary::TrialRow>& rows, std::int64_t trial,
              const vocabulary::Case& where, vocabulary::EstimatorId estimator,
              const std::array<double, 4>& rmse, bool diverged = false) {
  for (int j = 0; j < 4; ++j) {
    vocabulary::TrialRow row;
    row.trial = trial;
    row.plant = where.plant;
    row.scenario = where.scenario;
    row.measurement = where.measurement;
    row.status = "ok";
    row.l2_gain = std::numeric_limits<double>::quiet_NaN();
    row.estimator = estimator;
    row.state = j + 1;
    row.values.fill(0.0);
    row.values[vocabulary::index_of(vocabulary::MetricId::SteadyRmse)] =
        diverged ? std::numeric_limits<double>::quiet_NaN() : rmse[static_cast<std::size_t>(j)];
    row.diverged = diverged ? 1 : 0;
    rows.push_back(row);
  }
}

// The ranking of a campaign's stored trials is their objective sorted worst first (ties in
// trial order), recomputed here independently of worst_case_objective(): √Σ_j rmse_j² of the
// EKF, and the EKF's x2 RMSE over the H∞ observer's; a diverged EKF ranks first; rows of
// another case and a failed trial take no part.
TEST(WorstCaseStudy, RankTrialsIsTheStoredObjectiveSortedWorstFirst) {
  using vocabulary::EstimatorId;
  const vocabulary::Case where{"nlpv", "short", "full"}, other{"nlpv", "short", "angles"};
  std::mt19937_64 random(17);
  std::uniform_real_distribution<double> uniform(0.01, 1.0);
  std::vector<vocabulary::TrialRow> rows;
  std::vector<std::array<double, 4>> ekf(10), hinf(10);
  for (std::int64_t trial = 0; trial < 10; ++trial) {
    const auto i = static_cast<std::size_t>(trial);
    for (auto& v : ekf[i]) v = uniform(random);
    for (auto& v : hinf[i]) v = uniform(random);
    if (trial == 7) ekf[i] = ekf[3];  // a tie
    add_rows(rows, trial, where, EstimatorId::Hinf, hinf[i]);
    add_rows(rows, trial, where, EstimatorId::Ekf, ekf[i], trial == 5);
    add_rows(rows, trial, other, EstimatorId::Ekf, {9, 9, 9, 9});
  }
  vocabulary::TrialRow failed;
  failed.trial = 10;
  failed.plant = where.plant;
  failed.scenario = where.scenario;
  failed.status = "failed";
  rows.push_back(failed);

  WorstCaseSettings norm, ratio;
  norm.estimator = ratio.estimator = EstimatorId::Ekf;
  ratio.objective = WorstCaseObjective::RmseRatio;
  ratio.versus = EstimatorId::Hinf;
  ratio.state = 2;
  for (const WorstCaseSettings& settings : {norm, ratio}) {
    std::vector<std::pair<double, std::int64_t>> expected;  // (value, trial)
    for (std::int64_t trial = 0; trial < 10; ++trial) {
      const auto i = static_cast<std::size_t>(trial);
      double value = std::hypot(std::hypot(ekf[i][0], ekf[i][1]), std::hypot(ekf[i][2], ekf[i][3]));
      if (settings.objective == WorstCaseObjective::RmseRatio) value = ekf[i][1] / hinf[i][1];
      expected.push_back({trial == 5 ? kInf : value, trial});
    }
    std::sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    const MonteCarloRanking mc = rank_trials(rows, where, settings);
    EXPECT_EQ(mc.trials, 10);
    ASSERT_EQ(mc.ranked.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(mc.ranked[k].trial, expected[k].second) << "rank " << k;
      if (std::isinf(expected[k].first))
        EXPECT_EQ(mc.ranked[k].value, expected[k].first) << "rank " << k;
      else
        EXPECT_NEAR(mc.ranked[k].value, expected[k].first, 1e-14 * expected[k].first)
            << "rank " << k;
    }
    EXPECT_EQ(mc.worst()->trial, 5);
  }
}

// γ bounds the L2 gain on covered trials only, and only a finite gain above it is a violation.
TEST(WorstCaseStudy, TheCertificateVerdictAppliesToTheCoveredL2GainOnly) {
  auto verdict = [](WorstCaseObjective objective, bool covered, double l2_gain) {
    TrialResult replay;
    replay.covered = covered;
    replay.l2_gain = l2_gain;
    return certificate_verdict(objective, replay, 1.5);
  };
  const auto gain = WorstCaseObjective::L2Gain;
  EXPECT_TRUE(verdict(gain, true, 1.6).violation);
  EXPECT_TRUE(verdict(gain, true, 1.6).applies);
  EXPECT_FALSE(verdict(gain, true, 1.5).violation);  // γ itself is within the bound
  EXPECT_FALSE(verdict(gain, true, kInf).violation);
  EXPECT_FALSE(verdict(gain, true, std::numeric_limits<double>::quiet_NaN()).violation);
  EXPECT_FALSE(verdict(gain, false, 1.6).applies);
  EXPECT_FALSE(verdict(gain, false, 1.6).violation);
  EXPECT_FALSE(verdict(WorstCaseObjective::SteadyRmse, true, 1.6).applies);
  EXPECT_FALSE(verdict(WorstCaseObjective::SteadyRmse, true, 1.6).violation);
}

// The study against a campaign it ran itself: the ranking of the stored trials is the ranking
// of the same trials run again (bit for bit), the search runs on the worst one's noise from the
// three worst, and worst_case.json reports that maximum.
TEST(WorstCaseStudy, RanksTheCampaignAsItsTrialsReplayAndStartsFromTheWorst) {
  const fs::path dir = testing::scratch_directory("worst_study");
  const Config config = parse_config(kCase, "w.toml");
  RunOptions run;
  run.out_dir = (dir / "mc").string();
  run.threads = 2;
  ASSERT_EQ(run_campaign(config, run).outcome, RunOutcome::Completed);

  WorstCaseRequest request;
  request.config = config;
  request.settings.estimator = vocabulary::EstimatorId::Ekf;
  request.settings.evaluations = 30;
  request.where = {"nlpv", "short", "full"};
  request.case_config =
      worst_case_config(config, PlantKind::Nlpv, "short", Measurement::Full, request.settings);
  request.campaign_dir = run.out_dir;
  const WorstCaseSummary s = run_worst_case_study(request);

  const TrialSetup setup = case_setup(config);
  TrialWorkspace workspace{sim::Arm(config.arm)};
  std::vector<std::pair<double, std::int64_t>> replayed;
  for (std::int64_t i = 0; i < 12; ++i)
    replayed.push_back({worst_case_objective(run_trial(setup, config.campaign.seed,
                                                       static_cast<std::uint64_t>(i), workspace),
                                             s.settings),
                        i});
  std::stable_sort(replayed.begin(), replayed.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  EXPECT_EQ(s.monte_carlo.trials, 12);
  ASSERT_EQ(s.monte_carlo.ranked.size(), replayed.size());
  for (std::size_t k = 0; k < replayed.size(); ++k) {
    EXPECT_EQ(s.monte_carlo.ranked[k].trial, replayed[k].second) << "rank " << k;
    EXPECT_EQ(s.monte_carlo.ranked[k].value, replayed[k].first) << "rank " << k;
  }
  EXPECT_EQ(s.settings.noise_trial, static_cast<std::uint64_t>(replayed[0].second));
  EXPECT_EQ(s.settings.starts.size(), 3u);
  EXPECT_TRUE(s.replayed_monte_carlo_max);
  EXPECT_EQ(s.json["monte_carlo"]["max"].get<double>(), replayed[0].first);
  EXPECT_EQ(s.json["monte_carlo"]["max_trial"].get<std::int64_t>(), replayed[0].second);
  EXPECT_GE(s.found.value, replayed[0].first);
  EXPECT_EQ(s.replayed_value, s.found.value);
  EXPECT_FALSE(s.certificate.applies);  // a steady-RMSE search makes no claim about γ
  fs::remove_all(dir);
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
