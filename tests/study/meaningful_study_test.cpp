// What makes the study mean something (issue: steady-state metrics, the torque input, the
// measurement axis, certificate coverage, findings first), each against an independent
// computation: finite differences of the plant, the Simbody linearization, the export.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "hinfmc/config/config.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
#include "hinfmc/estimators/ukf.hpp"
#include "hinfmc/model/calibration.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/trial.hpp"
#include "hinfmc/sim/arm.hpp"
#include "hinfmc/sim/plants.hpp"
#include "tests/support/cli_runner.hpp"

namespace hinfmc::study {
namespace {

namespace fs = std::filesystem;
using testing::run_hinfmc;
using testing::slurp;

/// max_k |(x₁(k+1) − x₁(k−1)) / 2Δt − x₂(k)| over a trajectory of the nlpv plant, relative to
/// max |x₂|, for the input model `input` (ω and ΔA included).
double kinematic_mismatch(sim::InputModel input) {
  const Config config = default_config();
  const std::vector<sim::StateMatrix> vertices = nominal_vertices(config);
  sim::NlpvModel model;
  model.A1 = vertices[0];
  model.A2 = vertices[1];
  model.B = sim::driven_input_rows(input, sim::InputMatrix::Identity(4, 4));
  model.input = input;
  sim::ModelUncertainty delta;
  delta.delta_A = 0.05 * sim::StateMatrix::Ones();
  const double dt = 1e-4;
  sim::NlpvPlant plant(
      model, delta, [](double t) { return 0.5 + 0.5 * std::sin(t); }, dt);
  plant.reset(sim::State(0.1, 0.2, -0.1, 0.3), 0);
  std::vector<sim::State> x{plant.state()};
  for (int k = 0; k < 20000; ++k) {
    const double t = k * dt;
    const sim::Input u = sim::Input::Constant(4, std::sin(2 * t));
    const sim::State omega(5e-3 * std::sin(7 * t), 5e-3 * std::cos(3 * t), -5e-3, 5e-3);
    x.push_back(plant.step(u, omega));
  }
  double worst = 0, scale = 0;
  for (std::size_t k = 1; k + 1 < x.size(); ++k) {
    for (int j : {0, 2}) {
      const double rate = (x[k + 1][j] - x[k - 1][j]) / (2 * dt);
      worst = std::max(worst, std::abs(rate - x[k][j + 1]));
      scale = std::max(scale, std::abs(x[k][j + 1]));
    }
  }
  return worst / scale;
}

TEST(InputModel, TorqueInputKeepsTheRatesTheAnglesDerivatives) {
  // Central differences are second order: at Δt = 10⁻⁴ s the torque input agrees to ~10⁻⁷;
  // the paper's input (Bu, Φ, ω and ΔA·x on the kinematic rows too) misses by O(|u|).
  EXPECT_LT(kinematic_mismatch(sim::InputModel::Torque), 1e-6);
  EXPECT_GT(kinematic_mismatch(sim::InputModel::Paper), 1e-2);
}

TEST(Coverage, ATrialInsideTheCertifiedSetIsCoveredAndOneOutsideIsNot) {
  Config config = default_config();
  config.campaign.estimators = {vocabulary::EstimatorId::Direct};
  config.uncertainty.payload = UncertaintyModel::Payload::Fixed;
  config.uncertainty.payload_mean = config.arm.payload;  // the nominal arm
  config.uncertainty.delta_a_bound = 0.05;               // below L_φ = 0.09
  TrialWorkspace workspace{sim::Arm(config.arm)};
  const TrialSetup inside =
      make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, vertices_only(config));
  EXPECT_EQ(inside.certified_L_phi, 0.09);
  for (std::uint64_t index = 0; index < 5; ++index) {
    const TrialResult r = run_trial(inside, 1, index, workspace);
    EXPECT_TRUE(r.covered) << index;
    EXPECT_EQ(r.uncertainty_norm, r.delta_a_norm);  // the nominal payload moves no vertex
    EXPECT_LE(r.uncertainty_norm, 0.05);
  }
  // The same trials on the multibody arm: never covered (the structure differs).
  const TrialSetup multibody =
      make_trial_setup(config, paper_scenario(1), PlantKind::Multibody, vertices_only(config));
  EXPECT_FALSE(run_trial(multibody, 1, 0, workspace).covered);
  // A heavy payload moves the vertices far beyond L_φ.
  config.uncertainty.payload_mean = 1.5;
  const TrialSetup outside =
      make_trial_setup(config, paper_scenario(1), PlantKind::Nlpv, vertices_only(config));
  const TrialResult r = run_trial(outside, 1, 0, workspace);
  EXPECT_FALSE(r.covered);
  EXPECT_GT(r.uncertainty_norm, 1.0);
}

TEST(Coverage, PayloadLphiCoversTheRangeAndBoundedRealCertifiesIt) {
  Config config = default_config();
  const double wanted = payload_L_phi(config, 0.0, 1.0);
  // The independent value: Simbody's linearization at the range's ends (the norm grows with
  // the distance from the nominal 0.5 kg, so an end is the maximum).
  const std::vector<sim::StateMatrix> nominal = nominal_vertices(config);
  double expected = 0;
  for (double payload : {0.0, 1.0}) {
    sim::ArmParameters arm = config.arm;
    arm.payload = payload;
    sim::Arm simbody(arm);
    for (std::size_t i = 0; i < 2; ++i) {
      const sim::StateMatrix A = simbody.linearize(config.operating_points[i]).A;
      expected = std::max(expected,
                          Eigen::JacobiSVD<sim::StateMatrix>(A - nominal[i]).singularValues()[0]);
    }
  }
  EXPECT_NEAR(wanted, expected + config.uncertainty.delta_a_bound, 1e-5 * wanted);
  PayloadCertificate certificate;
  const DesignedObserver design = design_for_payload(config, Measurement::Full, 0.5, certificate);
  EXPECT_TRUE(certificate.feasible);
  EXPECT_EQ(certificate.certified_lo, 0.0);
  EXPECT_EQ(certificate.certified_hi, 1.0);
  EXPECT_EQ(design.result.problem.L_phi, wanted);
}

// The bisection of L_phi = "payload" on a predicate with a known boundary: it returns the
// boundary to within the tolerance from below (never an infeasible s), 1 when all is feasible.
TEST(Coverage, BisectionFindsTheLargestFeasibleIntervalFromBelow) {
  for (double boundary : {0.0, 0.013, 0.37, 0.5, 0.999}) {
    int calls = 0;
    const double s = bisect_largest(
        [&](double x) {
          ++calls;
          return x <= boundary;
        },
        0.01);
    EXPECT_LE(s, boundary) << boundary;
    EXPECT_GT(s, boundary - 0.01) << boundary;
    EXPECT_LE(calls, 9);
  }
  EXPECT_EQ(bisect_largest([](double) { return true; }, 0.01), 1.0);
}

class StudyCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::scratch_directory("study"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  fs::path dir_;
};

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
  return out;
}

// The covered fraction printed by `run` and stored in summary.json equals the share of trials
// whose stored payload and ‖ΔA‖ lie inside the set, recomputed here with Simbody's own
// linearization (the trials use the closed-form one).
TEST_F(StudyCli, CoveredFractionEqualsTheShareRecomputedFromTheStoredUncertainty) {
  const std::string config =
      "[campaign]\nseed = 4\ntrials = 24\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
      "estimators = [\"direct\"]\n[uncertainty]\npayload_min = 0.497\npayload_max = 0.503\n"
      "delta_a_bound = 0.06\n";
  const testing::CliRun run =
      run_hinfmc("run " + write("c.toml", config) + " --out " + path("c") + " --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_EQ(run_hinfmc("export " + path("c") + " --csv " + path("c.csv")).exit_code, 0);
  const Config defaults = default_config();
  const std::vector<sim::StateMatrix> nominal = nominal_vertices(defaults);
  std::istringstream csv(slurp(path("c.csv")));
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.rfind("trial,plant,scenario,measurement,status,payload,delta_a_norm,"
                       "uncertainty_norm,covered,",
                       0),
            0u);
  std::map<long, bool> covered;
  while (std::getline(csv, line)) {
    const auto c = cells(line);
    if (c[11] != "1") continue;  // one row per trial
    sim::ArmParameters arm = defaults.arm;
    arm.payload = std::stod(c[5]);
    sim::Arm simbody(arm);
    double norm = 0;
    for (std::size_t i = 0; i < 2; ++i)
      norm = std::max(norm, Eigen::JacobiSVD<sim::StateMatrix>(
                                simbody.linearize(defaults.operating_points[i]).A - nominal[i])
                                .singularValues()[0]);
    covered[std::stol(c[0])] = norm + std::stod(c[6]) <= 0.09;
    EXPECT_EQ(c[8], covered[std::stol(c[0])] ? "1" : "0") << line;
  }
  ASSERT_EQ(covered.size(), 24u);
  long count = 0;
  for (const auto& [trial, inside] : covered) count += inside;
  ASSERT_GT(count, 0);  // the set-up makes a mix
  ASSERT_LT(count, 24);
  const auto summary = nlohmann::json::parse(slurp(path("c/summary.json")));
  EXPECT_EQ(summary["coverage"][0]["covered"], count);
  EXPECT_EQ(summary["coverage"][0]["trials"], 24);
  EXPECT_NE(run.out.find("coverage: " + std::to_string(count) + " of 24 trials"), std::string::npos)
      << run.out;
  // The headline statistics split by coverage: each side's mean is the mean of the stored
  // steady RMSE over exactly the trials recomputed as covered (or not).
  std::istringstream rows(slurp(path("c.csv")));
  std::getline(rows, line);
  std::map<int, std::vector<double>> inside, outside;
  while (std::getline(rows, line)) {
    const auto c = cells(line);
    (covered[std::stol(c[0])] ? inside : outside)[std::stoi(c[11])].push_back(std::stod(c[12]));
  }
  ASSERT_EQ(summary["coverage_split"].size(), 4u);  // direct × 4 states
  for (const auto& cell : summary["coverage_split"]) {
    const int state = cell["state"];
    double mean_in = 0, mean_out = 0;
    for (double v : inside[state]) mean_in += v / inside[state].size();
    for (double v : outside[state]) mean_out += v / outside[state].size();
    EXPECT_EQ(cell["covered"]["n"], inside[state].size());
    EXPECT_NEAR(cell["covered"]["mean"].get<double>(), mean_in, 1e-12 * mean_in);
    EXPECT_EQ(cell["not_covered"]["n"], outside[state].size());
    EXPECT_NEAR(cell["not_covered"]["mean"].get<double>(), mean_out, 1e-12 * mean_out);
  }
  EXPECT_NE(slurp(path("c/report.md")).find("inside and outside the certified set"),
            std::string::npos);
}

// With C = I the measurement itself is the estimate to beat; the findings must say so where
// it is true. Independent of the summary: from the export, the states on which direct has the
// lower steady RMSE in every one of the 20 trials (exact Wilcoxon p = 2⁻¹⁹, far below 0.05
// after Holm's factor) must be named; states where H∞ wins at least half must not.
TEST_F(StudyCli, WithFullMeasurementTheFindingsSayWhenTheMeasurementBeatsTheEstimators) {
  const std::string config =
      "[campaign]\nseed = 2\ntrials = 20\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
      "estimators = [\"hinf\", \"direct\"]\n";
  const testing::CliRun run =
      run_hinfmc("run " + write("f.toml", config) + " --out " + path("f") + " --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_EQ(run.out.rfind("Findings", 0), 0u) << run.out.substr(0, 200);
  ASSERT_EQ(run_hinfmc("export " + path("f") + " --csv " + path("f.csv")).exit_code, 0);
  std::map<std::pair<long, int>, std::map<std::string, double>> steady;
  std::istringstream csv(slurp(path("f.csv")));
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    const auto c = cells(line);
    steady[{std::stol(c[0]), std::stoi(c[11])}][c[10]] = std::stod(c[12]);
  }
  std::vector<int> direct_always, hinf_often;
  for (int state = 1; state <= 4; ++state) {
    int direct_wins = 0;
    for (long trial = 0; trial < 20; ++trial) {
      auto& v = steady[{trial, state}];
      direct_wins += v["direct"] < v["hinf"];
    }
    if (direct_wins == 20) direct_always.push_back(state);
    if (direct_wins <= 10) hinf_often.push_back(state);
  }
  ASSERT_FALSE(direct_always.empty()) << "the seeded campaign no longer shows the effect";
  std::string expected = "H∞ (";
  for (std::size_t i = 0; i < direct_always.size(); ++i)
    expected += (i ? ", x" : "x") + std::to_string(direct_always[i]);
  const auto baseline = run.out.find("baseline: ");
  ASSERT_NE(baseline, std::string::npos);
  const std::string sentence = run.out.substr(baseline, run.out.find('\n', baseline) - baseline);
  if (hinf_often.empty()) {
    EXPECT_NE(sentence.find(expected + ") loses to direct"), std::string::npos) << sentence;
  }
  EXPECT_NE(sentence.find(expected), std::string::npos) << sentence;
  for (int state : hinf_often)
    EXPECT_EQ(sentence.find("x" + std::to_string(state)), std::string::npos) << sentence;
  // The same verdict opens the report.
  const std::string md = slurp(path("f/report.md"));
  EXPECT_LT(md.find("## Findings"), md.find("## The baseline check in detail"));
  EXPECT_NE(md.find(sentence.substr(10)), std::string::npos) << sentence;
}

// Verdicts with a margin, end to end: every headline pair of summary.json carries the paired
// ratio, its 95 % CI and TOST p, recomputed here from the exported per-trial values (log
// ratios, Student t from Boost.Math), and a verdict that follows the rule from them and the
// stored Holm p. With matched noise the EKF and the UKF agree to about 1e-5, so they are
// equivalent on every state and the findings say so in one line; a wider margin turns the
// filters' small differences with direct into equivalence, never into a difference.
TEST_F(StudyCli, VerdictsUseTheMarginInSummaryJsonAndTheFindings) {
  const std::string config =
      "[campaign]\nseed = 3\ntrials = 20\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
      "estimators = [\"ekf\", \"ukf\", \"direct\"]\n";
  const testing::CliRun run =
      run_hinfmc("run " + write("v.toml", config) + " --out " + path("v") + " --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("EKF and UKF are equivalent on every state (within ±5 %)."),
            std::string::npos)
      << run.out;
  ASSERT_EQ(run_hinfmc("export " + path("v") + " --csv " + path("v.csv")).exit_code, 0);
  std::map<std::pair<std::string, int>, std::vector<double>> steady;  // (estimator, state)
  std::istringstream csv(slurp(path("v.csv")));
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    const auto c = cells(line);
    steady[{c[10], std::stoi(c[11])}].push_back(std::stod(c[12]));  // in trial order
  }
  const auto summary = nlohmann::json::parse(slurp(path("v/summary.json")));
  EXPECT_EQ(summary["campaign"]["margin"].get<double>(), 0.05);
  int checked = 0;
  for (const auto& p : summary["paired"]) {
    if (p["metric"] != "steady_rmse") continue;
    const auto& a = steady.at({p["estimator"].get<std::string>(), p["state"].get<int>()});
    const auto& b = steady.at({p["reference"].get<std::string>(), p["state"].get<int>()});
    ASSERT_EQ(a.size(), 20u);
    double mean = 0, m2 = 0;
    for (std::size_t i = 0; i < a.size(); ++i) mean += std::log(a[i] / b[i]) / 20.0;
    for (std::size_t i = 0; i < a.size(); ++i) m2 += std::pow(std::log(a[i] / b[i]) - mean, 2);
    const double se = std::sqrt(m2 / 19.0) / std::sqrt(20.0);
    const boost::math::students_t t(19);
    const double q = boost::math::quantile(t, 0.975);
    const double lo = std::exp(mean - q * se), hi = std::exp(mean + q * se);
    EXPECT_NEAR(p["ratio"].get<double>(), std::exp(mean), 1e-12);
    EXPECT_NEAR(p["ratio_ci95"][0].get<double>(), lo, 1e-10 * lo);
    EXPECT_NEAR(p["ratio_ci95"][1].get<double>(), hi, 1e-10 * hi);
    const double tost =
        std::max(boost::math::cdf(boost::math::complement(t, (mean + std::log(1.05)) / se)),
                 boost::math::cdf(t, (mean - std::log(1.05)) / se));
    // On the log scale: the export's 17 digits leave a relative error of ~1e-8 in a p-value
    // of 1e-120, far out in the t tail.
    EXPECT_NEAR(std::log(p["tost_p"].get<double>()), std::log(tost),
                1e-6 * std::abs(std::log(tost)) + 1e-9);
    const double holm = p["holm_p"].get<double>(), win = p["win_rate"].get<double>();
    std::string expected = "inconclusive";
    if (lo > 1 / 1.05 && hi < 1.05)
      expected = "equivalent";
    else if (hi < 1 / 1.05 && holm < 0.05 && win > 0.5)
      expected = "better";
    else if (lo > 1.05 && holm < 0.05 && win < 0.5)
      expected = "worse";
    EXPECT_EQ(p["verdict"], expected) << p.dump();
    ++checked;
  }
  EXPECT_EQ(checked, 3 * 4);  // ekf–ukf, ekf–direct, ukf–direct per state
  // margin = 0.5: no verdict moves from equivalent to a difference, and every difference
  // whose CI lies within [1/1.5, 1.5] becomes equivalent.
  const testing::CliRun wide =
      run_hinfmc("run " + write("w.toml", config + "[metrics]\nmargin = 0.5\n") + " --out " +
                 path("w") + " --threads 2");
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  const auto widened = nlohmann::json::parse(slurp(path("w/summary.json")));
  EXPECT_EQ(widened["campaign"]["margin"].get<double>(), 0.5);
  for (std::size_t i = 0; i < summary["paired"].size(); ++i) {
    const auto& narrow = summary["paired"][i];
    const auto& broad = widened["paired"][i];
    if (narrow["metric"] != "steady_rmse") continue;
    if (narrow["verdict"] == "equivalent") {
      EXPECT_EQ(broad["verdict"], "equivalent");
    }
    const double lo = broad["ratio_ci95"][0].get<double>(), hi = broad["ratio_ci95"][1];
    EXPECT_EQ(broad["verdict"] == "equivalent", lo > 1 / 1.5 && hi < 1.5) << broad.dump();
  }
}

// What is certified is said as it is: with the bounded-real design L_φ does not enter the
// LMI, so the coverage set is "declared"; with the paper formulation it enters and the set is
// "certified". And the observer that runs (its discrete current form) is called certified or
// uncertified by its own stored bound, beside H∞ in every verdict where it has none.
TEST_F(StudyCli, TheFindingsSayWhatIsCertifiedAndWhatIsOnlyDeclared) {
  const std::string base =
      "[campaign]\nseed = 2\ntrials = 2\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
      "measurements = [\"full\", \"angles\"]\nestimators = [\"hinf\", \"direct\"]\n";
  const testing::CliRun bounded =
      run_hinfmc("run " + write("b.toml", base) + " --out " + path("b") + " --threads 2");
  ASSERT_EQ(bounded.exit_code, 0) << bounded.err;
  const auto summary = nlohmann::json::parse(slurp(path("b/summary.json")));
  ASSERT_EQ(summary["coverage"].size(), 2u);
  for (const auto& c : summary["coverage"]) EXPECT_EQ(c["uncertainty_set"], "declared");
  EXPECT_NE(bounded.out.find("inside the declared set (L_φ = 0.09, not in the LMI)"),
            std::string::npos)
      << bounded.out;
  EXPECT_EQ(bounded.out.find("inside the certified set"), std::string::npos) << bounded.out;
  // The multibody arm's trials are never covered, and its sentence uses the same word.
  const testing::CliRun multibody = run_hinfmc(
      "run " +
      write("mb.toml", std::string(base).replace(base.find("[\"nlpv\"]"), 8, "[\"multibody\"]")) +
      " --out " + path("mb") + " --threads 2 --trials 1");
  ASSERT_EQ(multibody.exit_code, 0) << multibody.err;
  EXPECT_NE(multibody.out.find("0 of 1 trials inside the declared set: the multibody arm"),
            std::string::npos)
      << multibody.out;
  int uncertified = 0, certified = 0;
  for (const auto& d : summary["design"]) {
    EXPECT_EQ(d["uncertainty_set"], "declared");
    ASSERT_TRUE(d["current_form_bound"].is_number());
    const double bound = d["current_form_bound"].get<double>();
    const std::string label = "nlpv/paper-1/" + d["measurement"].get<std::string>() + ":";
    const std::size_t block = bounded.out.find(label);
    ASSERT_NE(block, std::string::npos) << label;
    const std::string text = bounded.out.substr(block, bounded.out.find("\n\n", block) - block);
    if (bound >= 1) {
      ++uncertified;
      EXPECT_NE(text.find("H∞ uncertified: no certificate for its discrete current form"),
                std::string::npos)
          << text;
      EXPECT_NE(text.find("H∞ (uncertified) vs direct"), std::string::npos) << text;
    } else {
      ++certified;
      EXPECT_NE(text.find("H∞ certified in its discrete current form"), std::string::npos) << text;
      EXPECT_EQ(text.find("(uncertified)"), std::string::npos) << text;
    }
  }
  EXPECT_EQ(certified + uncertified, 2);
  std::printf("current form: %d certified, %d uncertified\n", certified, uncertified);
  // A calibrated observer with C = I keeps only candidates whose current form is certified.
  const testing::CliRun calibrated =
      run_hinfmc("run " +
                 write("c.toml", base + "[hinf]\ntuning = \"calibrated\"\ndisk_radii = [0.5, 0.9]\n"
                                        "alphas = [0.0]\nnoise_weights = [1.0, 10.0]\n"
                                        "[calibration]\ntrials = 2\n") +
                 " --out " + path("c") + " --threads 2");
  ASSERT_EQ(calibrated.exit_code, 0) << calibrated.err;
  const std::size_t full = calibrated.out.find("nlpv/paper-1/full:");
  ASSERT_NE(full, std::string::npos) << calibrated.out;
  const std::string full_text =
      calibrated.out.substr(full, calibrated.out.find("\n\n", full) - full);
  EXPECT_NE(full_text.find("H∞ certified in its discrete current form (bound "), std::string::npos)
      << full_text;
  EXPECT_EQ(full_text.find("(uncertified)"), std::string::npos) << full_text;

  const std::string both = "measurements = [\"full\", \"angles\"]";
  const std::string full_only =
      std::string(base).replace(base.find(both), both.size(), "measurements = [\"full\"]");
  const testing::CliRun paper =
      run_hinfmc("run " +
                 write("p.toml", full_only + "[synthesis]\nformulation = \"paper\"\nL_f = 1.289\n"
                                             "P_at_least_identity = true\n") +
                 " --out " + path("p") + " --threads 2");
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  const auto paper_summary = nlohmann::json::parse(slurp(path("p/summary.json")));
  for (const auto& c : paper_summary["coverage"]) EXPECT_EQ(c["uncertainty_set"], "certified");
  EXPECT_NE(paper.out.find("inside the certified set"), std::string::npos) << paper.out;
}

// Two measurement configurations in one campaign: one certified design each, every case
// stored under its own measurement, and the angles-only design is the one for C = angles.
TEST_F(StudyCli, EachMeasurementConfigurationGetsItsOwnCertifiedDesign) {
  const std::string config =
      "[campaign]\nseed = 1\ntrials = 3\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
      "measurements = [\"full\", \"angles\"]\nestimators = [\"hinf\", \"ekf\", \"direct\"]\n";
  const testing::CliRun run =
      run_hinfmc("run " + write("m.toml", config) + " --out " + path("m") + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto summary = nlohmann::json::parse(slurp(path("m/summary.json")));
  std::map<std::string, double> gamma;
  for (const auto& d : summary["design"]) gamma[d["measurement"]] = d["gamma"];
  ASSERT_EQ(gamma.size(), 2u);
  EXPECT_NEAR(gamma["angles"], 17.6, 0.1);  // DESIGN.md: feasible at L_f = 0.5, γ ≈ 17.6
  EXPECT_LT(gamma["full"], 2.0);
  std::map<std::string, int> cases;
  for (const auto& g : summary["groups"]) ++cases[g["measurement"]];
  EXPECT_EQ(cases["full"], cases["angles"]);
  EXPECT_GT(cases["angles"], 0);
  // The paper's L_f = 1.289 with angles only is infeasible: said, with exit 3.
  const testing::CliRun infeasible = run_hinfmc(
      "run " + write("i.toml", config + "[synthesis]\nL_f = 1.289\n") + " --out " + path("i"));
  EXPECT_EQ(infeasible.exit_code, 3) << infeasible.err;
}

}  // namespace
}  // namespace hinfmc::study
