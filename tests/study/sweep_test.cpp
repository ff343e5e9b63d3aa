// Sweeps (issue: robustness curves): the [sweep] table, common random numbers checked against
// separate campaigns run one by one, shards and threads, and a point without a certified
// design kept as such.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/config/config.hpp"
#include "tests/support/cli_runner.hpp"

namespace hinfmc::study {
namespace {

namespace fs = std::filesystem;
using testing::run_hinfmc;
using testing::slurp;

/// A small nlpv campaign; {PAYLOAD} and {NOISE} are filled in by the tests.
const char* const kTemplate =
    "[campaign]\nseed = 3\ntrials = 6\nblock_size = 2\nplants = [\"nlpv\"]\n"
    "scenarios = [\"short\"]\nestimators = [\"hinf\", \"ekf\", \"direct\"]\n"
    "[scenario.short]\nbase = \"paper-1\"\nduration = 2.0\ninput = \"torque\"\n"
    "measurement_noise = {NOISE}\n[uncertainty]\npayload_max = {PAYLOAD}\n";

std::string filled(std::string text, const std::string& payload, const std::string& noise) {
  text.replace(text.find("{NOISE}"), 7, noise);
  text.replace(text.find("{PAYLOAD}"), 9, payload);
  return text;
}

TEST(SweepConfig, RangesListsAndTheirPointsReadAsWritten) {
  const Config config = parse_config(
      filled(kTemplate, "1.0", "0.01") +
          "[sweep]\nx = { key = \"uncertainty.payload_max\", from = 0.5, to = 3.0, points = 6 }\n"
          "y = { key = \"scenario.short.measurement_noise\", from = 1e-4, to = 1e-1, points = 4, "
          "scale = \"log\" }\n",
      "s.toml");
  ASSERT_EQ(config.sweep.axes.size(), 2u);
  EXPECT_EQ(config.sweep.points(), 24);
  const auto& x = config.sweep.axes[0].values;
  ASSERT_EQ(x.size(), 6u);
  EXPECT_EQ(x.front(), 0.5);
  EXPECT_EQ(x.back(), 3.0);
  EXPECT_NEAR(x[1], 1.0, 1e-15);
  const auto& y = config.sweep.axes[1].values;
  EXPECT_EQ(y.front(), 1e-4);
  EXPECT_EQ(y.back(), 1e-1);
  EXPECT_NEAR(y[1], 1e-3, 1e-18);
  EXPECT_NEAR(y[2], 1e-2, 1e-17);
  // Points are x-major; each point's configuration holds its values, nothing else moves.
  EXPECT_EQ(config.sweep.point_values(7), (std::vector<double>{1.0, 1e-1}));
  const Config point = sweep_point_config(config, 7);
  EXPECT_EQ(point.uncertainty.payload_max, 1.0);
  ASSERT_EQ(point.scenarios.size(), 1u);
  EXPECT_EQ(point.scenarios[0].measurement_noise, 1e-1);
  EXPECT_FALSE(point.sweep.active());
  EXPECT_EQ(point.campaign.trials, config.campaign.trials);
  EXPECT_EQ(point.campaign.seed, config.campaign.seed);
  // Integer values stay integers (a key that wants one accepts them).
  const Config listed =
      parse_config(filled(kTemplate, "1.0", "0.01") +
                       "[sweep]\nx = { key = \"calibration.q_points\", values = [3, 5] }\n",
                   "l.toml");
  EXPECT_TRUE(listed.sweep.axes[0].integers);
  EXPECT_EQ(sweep_point_config(listed, 1).calibration.q_points, 5);
}

TEST(SweepConfig, BadSweepsAreRefusedNamingTheKey) {
  const std::string base = filled(kTemplate, "1.0", "0.01");
  auto message = [&](const std::string& sweep) {
    try {
      parse_config(base + "[sweep]\n" + sweep, "bad.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("x = { key = \"campaign.seed\", values = [1, 2] }").find("outside [campaign]"),
            std::string::npos);
  EXPECT_NE(message("x = { key = \"uncertainty.payload_max\", from = 2.0, to = 1.0, points = 3 }")
                .find("above from"),
            std::string::npos);
  EXPECT_NE(message("x = { key = \"uncertainty.payload_max\", from = 0.0, to = 1.0, points = 3, "
                    "scale = \"log\" }")
                .find("> 0 on a log scale"),
            std::string::npos);
  EXPECT_NE(message("x = { key = \"uncertainty.payload_max\", values = [2.0, 1.0] }")
                .find("strictly increasing"),
            std::string::npos);
  // A value no point accepts names the point, the key and the table's own message.
  const std::string refused = message("x = { key = \"uncertainty.payload_max\", values = [-1.0] }");
  EXPECT_NE(refused.find("sweep point 0 (uncertainty.payload_max = -1)"), std::string::npos)
      << refused;
  EXPECT_NE(refused.find("payload_max"), std::string::npos);
  EXPECT_NE(
      message("x = { key = \"uncertainty.payload_maxx\", values = [1.0] }").find("payload_maxx"),
      std::string::npos);
  EXPECT_NE(message("x = { key = \"scenario.paper-1.dt\", values = [0.01] }")
                .find("[scenario.paper-1] table"),
            std::string::npos);
  EXPECT_NE(message("y = { key = \"uncertainty.payload_max\", values = [1.0] }").find("x"),
            std::string::npos);
  EXPECT_NE(
      message("x = { key = \"uncertainty.payload_max\", values = [1.0], typo = 1 }").find("typo"),
      std::string::npos);
}

class SweepCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::scratch_directory("sweep"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  /// Runs `arguments` (which write DIR), then exports DIR; returns the CSV.
  std::string run_and_export(const std::string& arguments, const std::string& dir) const {
    const testing::CliRun run = run_hinfmc(arguments);
    EXPECT_EQ(run.exit_code, 0) << arguments << "\n" << run.err;
    const testing::CliRun exported = run_hinfmc("export " + dir + " --csv " + dir + ".csv");
    EXPECT_EQ(exported.exit_code, 0) << exported.err;
    return slurp(dir + ".csv");
  }
  fs::path dir_;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The must-hold property: a sweep of N points equals N separate campaigns with the same seed,
// row for row, byte for byte apart from the sweep column — for a 2-D sweep over a table key
// and a scenario key. Threads and shards change nothing.
TEST_F(SweepCli, EachPointEqualsTheSeparateCampaignRowForRow) {
  const std::vector<std::string> payloads{"0.5", "3.0"}, noises{"0.001", "0.05"};
  const std::string sweep =
      filled(kTemplate, "1.0", "0.01") +
      "[sweep]\nx = { key = \"uncertainty.payload_max\", values = [0.5, 3.0] }\n"
      "y = { key = \"scenario.short.measurement_noise\", values = [0.001, 0.05] }\n";
  const std::string file = write("sweep.toml", sweep);
  const std::vector<std::string> swept = lines_of(
      run_and_export("run " + file + " --out " + path("s") + " --threads 2 --quiet", path("s")));
  ASSERT_GT(swept.size(), 1u);
  std::map<std::string, std::vector<std::string>> by_point;  // point → lines without it
  for (std::size_t i = 1; i < swept.size(); ++i) {
    const std::size_t comma = swept[i].find(',');
    by_point[swept[i].substr(0, comma)].push_back(swept[i].substr(comma + 1));
  }
  ASSERT_EQ(by_point.size(), 4u);
  int point = 0;
  for (const std::string& payload : payloads)
    for (const std::string& noise : noises) {
      const std::string name = "p" + std::to_string(point);
      const std::vector<std::string> plain = lines_of(
          run_and_export("run " + write(name + ".toml", filled(kTemplate, payload, noise)) +
                             " --out " + path(name) + " --quiet",
                         path(name)));
      ASSERT_EQ(swept[0], "sweep_point," + plain[0]);
      const std::vector<std::string> rows(plain.begin() + 1, plain.end());
      EXPECT_EQ(by_point[std::to_string(point)], rows) << "point " << point;
      ++point;
    }
  // Common random numbers: the payload drawn for a trial index scales with payload_max alone.
  // One thread, and two shards merged, give the same bytes.
  EXPECT_EQ(
      run_and_export("run " + file + " --out " + path("one") + " --threads 1 --quiet", path("one")),
      slurp(path("s.csv")));
  for (const char* shard : {"0/2", "1/2"})
    ASSERT_EQ(run_hinfmc("run " + file + " --out " + path(std::string("shard") + shard[0]) +
                         " --shard " + shard + " --quiet")
                  .exit_code,
              0);
  EXPECT_EQ(
      run_and_export("merge --out " + path("merged") + " " + path("shard0") + " " + path("shard1"),
                     path("merged")),
      slurp(path("s.csv")));
  // The summary names the axes and the points; the report draws the 2-D maps.
  const auto summary = nlohmann::json::parse(slurp(path("s/summary.json")));
  ASSERT_EQ(summary["sweep"]["axes"].size(), 2u);
  EXPECT_EQ(summary["sweep"]["points"][1]["values"], nlohmann::json::array({0.5, 0.05}));
  EXPECT_TRUE(fs::exists(path("s/fig/winner_nlpv_short_full.svg")));
  EXPECT_TRUE(fs::exists(path("s/fig/ratio_nlpv_short_full.svg")));
  EXPECT_NE(slurp(path("s/report.md")).find("Robustness curves"), std::string::npos);
  // The tables carry the point: tables.csv a last column, tables.tex one table per point.
  const std::string tables = slurp(path("s/tables.csv"));
  EXPECT_EQ(tables.substr(0, tables.find('\n')).substr(tables.find('\n') - 12), ",sweep_point");
  const std::string tex = slurp(path("s/tables.tex"));
  EXPECT_NE(tex.find("sweep point 3"), std::string::npos);
  EXPECT_EQ(tex.find("over 0 trials"), std::string::npos);  // every point's cells are found
  EXPECT_NE(tex.find("over 6 trials"), std::string::npos);
}

// A sweep killed mid-run and resumed, and a sweep run under MPI, give the uninterrupted run's
// export byte for byte.
TEST_F(SweepCli, KilledThenResumedOrUnderMpiEqualsTheUninterruptedRun) {
  std::string text = filled(kTemplate, "1.0", "0.01") +
                     "[sweep]\nx = { key = \"uncertainty.payload_max\", values = [0.5, 3.0] }\n";
  text.replace(text.find("trials = 6"), 10, "trials = 600");
  const std::string file = write("long.toml", text);
  const std::string reference =
      run_and_export("run " + file + " --out " + path("ref") + " --quiet", path("ref"));
  const std::string script = "sh -c '" + std::string(HINFMC_EXECUTABLE) + " run " + file +
                             " --out " + path("k") + " --quiet & pid=$!; while [ ! -s " +
                             path("k/results.sqlite") + " ]; do sleep 0.01; done; sleep 0.2; " +
                             "kill -KILL $pid; wait $pid; true'";
  ASSERT_EQ(std::system(script.c_str()), 0);
  EXPECT_EQ(run_and_export("run " + file + " --out " + path("k") + " --resume --quiet", path("k")),
            reference);
  // Under MPI when this build has it (the sanitizer build does not) and mpirun is present.
  if (HINFMC_TESTS_WITH_MPI && std::system("command -v mpirun >/dev/null 2>&1") == 0) {
    const std::string mpi = "mpirun --allow-run-as-root --oversubscribe -n 2 " +
                            std::string(HINFMC_EXECUTABLE) + " run " + file + " --out " +
                            path("mpi") + " --threads 1 --quiet > " + path("mpi.log") + " 2>&1";
    ASSERT_EQ(std::system(mpi.c_str()), 0) << slurp(path("mpi.log"));
    ASSERT_EQ(run_hinfmc("export " + path("mpi") + " --csv " + path("mpi.csv")).exit_code, 0);
    EXPECT_EQ(slurp(path("mpi.csv")), reference);
  }
}

// A 1-D sweep: curves, crossovers recomputed from the summary's own paired cells, and a
// resumed run that equals the uninterrupted one.
TEST_F(SweepCli, CurvesAndCrossoversComeFromThePairedCellsOfEachPoint) {
  const std::string file = write(
      "noise.toml", filled(kTemplate, "1.0", "0.01") +
                        "[sweep]\nx = { key = \"scenario.short.measurement_noise\", from = 1e-4, "
                        "to = 1e-1, points = 4, scale = \"log\" }\n");
  const testing::CliRun run = run_hinfmc("run " + file + " --out " + path("n") + " --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("sweep over scenario.short.measurement_noise: 4 points"),
            std::string::npos)
      << run.out;
  const auto summary = nlohmann::json::parse(slurp(path("n/summary.json")));
  // Every crossover lies between two adjacent points whose paired mean differences have
  // opposite signs (read back from summary.json's paired cells).
  for (const auto& c : summary["sweep"]["crossovers"]) {
    std::vector<double> d;
    for (const auto& p : summary["paired"])
      if (p["estimator"] == c["estimator"] && p["reference"] == c["reference"] &&
          p["state"] == c["state"] && p["metric"] == "steady_rmse")
        d.push_back(p["mean_diff"].get<double>());
    ASSERT_EQ(d.size(), 4u);
    const std::vector<double> x{1e-4, 1e-3, 1e-2, 1e-1};
    bool bracketed = false;
    for (std::size_t i = 0; i + 1 < d.size(); ++i)
      bracketed = bracketed || (d[i] * d[i + 1] < 0 && c["at"].get<double>() > x[i] &&
                                c["at"].get<double>() < x[i + 1]);
    EXPECT_TRUE(bracketed) << c.dump();
  }
  EXPECT_TRUE(fs::exists(path("n/fig/sweep_nlpv_short_full.svg")));
  const std::string report = slurp(path("n/report.md"));
  EXPECT_NE(report.find("Crossovers"), std::string::npos);
  EXPECT_NE(report.find("Winner per point"), std::string::npos);
}

// A point whose synthesis has no certified solution is recorded, not dropped: its trials are
// failed with the reason, the summary marks it, the others run.
TEST_F(SweepCli, AnInfeasiblePointIsRecordedAsSuch) {
  const std::string file =
      write("lphi.toml", filled(kTemplate, "1.0", "0.01") +
                             "[synthesis]\nformulation = \"paper\"\n[sweep]\nx = { key = "
                             "\"synthesis.L_phi\", values = [0.05, 1000.0] }\n");
  const testing::CliRun run = run_hinfmc("run " + file + " --out " + path("l") + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto summary = nlohmann::json::parse(slurp(path("l/summary.json")));
  EXPECT_TRUE(summary["sweep"]["points"][0]["infeasible"].is_null());
  ASSERT_TRUE(summary["sweep"]["points"][1]["infeasible"].is_string());
  EXPECT_EQ(summary["failures"]["failed_trials"], 6);
  bool reason_named = false;
  for (const auto& r : summary["failures"]["reasons"])
    reason_named =
        reason_named || (r["sweep_point"] == 1 && r["count"] == 6 &&
                         r["reason"].get<std::string>().find("no certified design") == 0);
  EXPECT_TRUE(reason_named) << summary["failures"].dump();
  EXPECT_NE(slurp(path("l/report.md")).find("without a certified H∞ design"), std::string::npos);
}

// Points that share an infeasible design (a 2-D sweep whose y axis leaves the LMI alone) are
// each recorded infeasible; those that share a feasible one each run with its gains.
TEST_F(SweepCli, PointsSharingADesignShareItsFailureToo) {
  const std::string file =
      write("shared.toml", filled(kTemplate, "1.0", "0.01") +
                               "[synthesis]\nformulation = \"paper\"\n[sweep]\nx = { key = "
                               "\"synthesis.L_phi\", values = [0.05, 1000.0] }\ny = { key = "
                               "\"scenario.short.measurement_noise\", values = [0.001, 0.01] }\n");
  const testing::CliRun run = run_hinfmc("run " + file + " --out " + path("d") + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto summary = nlohmann::json::parse(slurp(path("d/summary.json")));
  const auto& points = summary["sweep"]["points"];
  ASSERT_EQ(points.size(), 4u);
  EXPECT_TRUE(points[0]["infeasible"].is_null());
  EXPECT_TRUE(points[1]["infeasible"].is_null());
  EXPECT_TRUE(points[2]["infeasible"].is_string());
  EXPECT_TRUE(points[3]["infeasible"].is_string());
  EXPECT_EQ(summary["failures"]["failed_trials"], 12);
  // The feasible points' H∞ rows exist and differ (their noise differs), from one design.
  int hinf_cells = 0;
  for (const auto& g : summary["groups"])
    if (g["estimator"] == "hinf" && g["metric"] == "steady_rmse" && g["n"] == 6) ++hinf_cells;
  EXPECT_EQ(hinf_cells, 8);  // 2 feasible points × 4 states
}

}  // namespace
}  // namespace hinfmc::study

namespace hinfmc::study {
namespace {

/// Tuned here, tested there: a payload sweep of arms heavier than the nominal 0.5 kg, every
/// estimator tuned on calibration trials of {CONDITIONS}.
const char* const kMistuning =
    "[campaign]\nseed = 5\ntrials = 12\nplants = [\"nlpv\"]\nscenarios = [\"torque-1\"]\n"
    "measurements = [\"full\"]\nestimators = [\"hinf\", \"ekf\"]\n"
    "[ekf]\nvariant = \"discrete\"\nnoise = \"tuned\"\n"
    "[calibration]\nconditions = \"{CONDITIONS}\"\ntrials = 4\nq_max = 1.0\nq_points = 21\n"
    "[uncertainty]\npayload = \"fixed\"\npayload_mean = 0.5\ndelta_a_bound = 0.0\n"
    "[scenario.torque-1]\nbase = \"paper-1\"\nduration = 5.0\ninput = \"torque\"\n"
    "[sweep]\nx = { key = \"uncertainty.payload_mean\", values = [0.5, 0.53, 0.6, 1.0] }\n";

/// The H∞-versus-EKF crossovers of a mistuning run: (state, at, better_above).
std::vector<std::tuple<int, double, std::string>> hinf_ekf_crossovers(const nlohmann::json& s) {
  std::vector<std::tuple<int, double, std::string>> found;
  for (const auto& c : s["sweep"]["crossovers"])
    if (c["estimator"] == "hinf" && c["reference"] == "ekf")
      found.emplace_back(c["state"].get<int>(), c["at"].get<double>(),
                         c["better_above"].get<std::string>());
  return found;
}

// An EKF tuned at the nominal model (tiny Q: the model is exact there) degrades fast as the
// payload grows; the H∞ observer, designed for a polytope, barely moves. Tuned at nominal,
// the curves cross inside the swept range (EKF better at the nominal payload, H∞ beyond);
// re-tuned at every payload ("test"), the EKF stays ahead over the whole range.
TEST_F(SweepCli, TunedAtNominalTheHinfCurveCrossesTheEkfsAndTunedOnTheTestItDoesNot) {
  std::string nominal = kMistuning;
  nominal.replace(nominal.find("{CONDITIONS}"), 12, "nominal");
  std::string test = kMistuning;
  test.replace(test.find("{CONDITIONS}"), 12, "test");
  for (const auto& [name, text] : {std::pair{"nominal", nominal}, std::pair{"test", test}}) {
    const testing::CliRun run = run_hinfmc("run " + write(std::string(name) + ".toml", text) +
                                           " --out " + path(name) + " --quiet --threads 2");
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  const auto tuned_nominal = nlohmann::json::parse(slurp(path("nominal/summary.json")));
  const auto tuned_test = nlohmann::json::parse(slurp(path("test/summary.json")));
  // At the nominal payload the two runs are the same experiment: the same numbers.
  auto point_zero = [](const nlohmann::json& s) {
    std::vector<double> means;
    for (const auto& g : s["groups"])
      if (g["sweep_point"] == 0) means.push_back(g["mean"].get<double>());
    return means;
  };
  EXPECT_EQ(point_zero(tuned_nominal), point_zero(tuned_test));
  // Tuned at nominal: on every state, EKF better below and H∞ above, inside (0.5, 1.0).
  const auto crossings = hinf_ekf_crossovers(tuned_nominal);
  std::set<int> crossed;
  for (const auto& [state, at, better_above] : crossings) {
    EXPECT_EQ(better_above, "hinf") << state;
    EXPECT_GT(at, 0.5);
    EXPECT_LT(at, 1.0);
    crossed.insert(state);
  }
  EXPECT_EQ(crossed, (std::set<int>{1, 2, 3, 4})) << tuned_nominal["sweep"].dump();
  // The report says what the tuning saw.
  EXPECT_NE(slurp(path("nominal/report.md")).find("Tuned here, tested there"), std::string::npos);
  EXPECT_NE(slurp(path("test/report.md")).find("each estimator is tuned where it is tested"),
            std::string::npos);
  // Tuned on the test conditions: no crossover at all.
  EXPECT_TRUE(hinf_ekf_crossovers(tuned_test).empty()) << tuned_test["sweep"].dump();
}

// A scenario's own conditions are the mistuning axis inside one campaign: its cases equal
// those of a campaign tuned on the same conditions campaign-wide, number for number, and the
// other scenario's cases stay tuned on the test conditions.
TEST_F(SweepCli, AScenariosOwnConditionsEqualTheSameConditionsCampaignWide) {
  // {SCENARIOS}, {CAMPAIGN} ([calibration] conditions) and {SCENARIO} (short-nominal's).
  const std::string common =
      "[campaign]\nseed = 2\ntrials = 6\nplants = [\"nlpv\"]\nscenarios = {SCENARIOS}\n"
      "estimators = [\"hinf\", \"ekf\"]\n[ekf]\nvariant = \"discrete\"\nnoise = \"tuned\"\n"
      "[calibration]\ntrials = 4\n{CAMPAIGN}\n"
      "[scenario.short]\nbase = \"paper-1\"\nduration = 3.0\ninput = \"torque\"\n"
      "[scenario.short-nominal]\nbase = \"paper-1\"\nduration = 3.0\ninput = \"torque\"\n"
      "{SCENARIO}\n";
  auto text = [&](const std::string& scenarios, const std::string& campaign_conditions,
                  const std::string& scenario_conditions) {
    std::string t = common;
    t.replace(t.find("{SCENARIOS}"), 11, scenarios);
    t.replace(t.find("{CAMPAIGN}"), 10, campaign_conditions);
    t.replace(t.find("{SCENARIO}"), 10, scenario_conditions);
    return t;
  };
  const std::string axis = text("[\"short\", \"short-nominal\"]", "", "conditions = \"nominal\"");
  const std::string wide = text("[\"short-nominal\"]", "conditions = \"nominal\"", "");
  for (const auto& [name, file] : {std::pair{"axis", axis}, std::pair{"wide", wide}}) {
    const testing::CliRun run = run_hinfmc("run " + write(std::string(name) + ".toml", file) +
                                           " --out " + path(name) + " --quiet");
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  auto means = [](const nlohmann::json& s, const std::string& scenario) {
    std::vector<double> out;
    for (const auto& g : s["groups"])
      if (g["scenario"] == scenario) out.push_back(g["mean"].get<double>());
    return out;
  };
  const auto on_axis = nlohmann::json::parse(slurp(path("axis/summary.json")));
  const auto campaign_wide = nlohmann::json::parse(slurp(path("wide/summary.json")));
  ASSERT_FALSE(means(on_axis, "short-nominal").empty());
  EXPECT_EQ(means(on_axis, "short-nominal"), means(campaign_wide, "short-nominal"));
  EXPECT_NE(means(on_axis, "short-nominal"), means(on_axis, "short"));
  const std::string report = slurp(path("axis/report.md"));
  EXPECT_NE(report.find("Cases: nlpv short-nominal full"), std::string::npos);
  EXPECT_NE(report.find("Cases: nlpv short full"), std::string::npos);
}

// The answer paragraph, recounted from summary.json's own cells: per tuning condition, the
// first estimator against the lowest-mean other model-based estimator of each case-state.
TEST_F(SweepCli, TheAnswerCountsTheFirstEstimatorsVerdictsAgainstTheBestOtherPerCondition) {
  const std::string file =
      write("answer.toml",
            "[campaign]\nseed = 4\ntrials = 8\nplants = [\"nlpv\"]\n"
            "scenarios = [\"short\", \"short-nominal\"]\nmeasurements = [\"full\", \"angles\"]\n"
            "estimators = [\"hinf\", \"ekf\", \"imm\", \"direct\"]\n"
            "[ekf]\nvariant = \"discrete\"\nnoise = \"tuned\"\n[imm]\npayloads = [0.0, 1.0]\n"
            "[calibration]\ntrials = 4\n"
            "[scenario.short]\nbase = \"paper-1\"\nduration = 3.0\ninput = \"torque\"\n"
            "[scenario.short-nominal]\nbase = \"paper-1\"\nduration = 3.0\ninput = \"torque\"\n"
            "conditions = \"nominal\"\n");
  const testing::CliRun run = run_hinfmc("run " + file + " --out " + path("a") + " --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto summary = nlohmann::json::parse(slurp(path("a/summary.json")));
  // (scenario, measurement, state) → estimator → mean steady RMSE; and hinf's verdicts.
  std::map<std::tuple<std::string, std::string, int>, std::map<std::string, double>> means;
  for (const auto& g : summary["groups"])
    if (g["metric"] == "steady_rmse")
      means[{g["scenario"], g["measurement"], g["state"]}][g["estimator"]] =
          g["mean"].get<double>();
  std::map<std::string, std::map<std::string, int>> counts;  // scenario → verdict → count
  for (const auto& [where, by_estimator] : means) {
    const auto& [scenario, measurement, state] = where;
    const std::string best = by_estimator.at("ekf") <= by_estimator.at("imm") ? "ekf" : "imm";
    for (const auto& p : summary["paired"])
      if (p["metric"] == "steady_rmse" && p["scenario"] == scenario &&
          p["measurement"] == measurement && p["state"] == state && p["estimator"] == "hinf" &&
          p["reference"] == best)
        ++counts[scenario][p["verdict"].get<std::string>()];
  }
  auto expected = [&](const std::string& scenario) {
    std::string parts;
    int total = 0;
    for (const auto& [word, stored] :
         std::vector<std::pair<std::string, std::string>>{{"better", "better"},
                                                          {"worse", "worse"},
                                                          {"equivalent", "equivalent"},
                                                          {"inconclusive", "inconclusive"}}) {
      const int n = counts[scenario][stored];
      total += n;
      if (n) parts += (parts.empty() ? "" : ", ") + word + " on " + std::to_string(n);
    }
    return parts + " of " + std::to_string(total) + " case-states";
  };
  const std::string report = slurp(path("a/report.md"));
  const std::size_t answer = report.find("The answer. ");
  ASSERT_NE(answer, std::string::npos);
  const std::string paragraph = report.substr(answer, report.find('\n', answer) - answer);
  EXPECT_NE(paragraph.find("Tuned on the test conditions: H∞ against the best of"),
            std::string::npos)
      << paragraph;
  EXPECT_NE(paragraph.find(expected("short")), std::string::npos)
      << paragraph << "\nexpected " << expected("short");
  EXPECT_NE(paragraph.find("Tuned at the nominal model: H∞ against the best of"), std::string::npos)
      << paragraph;
  EXPECT_NE(paragraph.find(expected("short-nominal")), std::string::npos)
      << paragraph << "\nexpected " << expected("short-nominal");
  // stdout opens with the same answer, wrapped to 100 columns.
  EXPECT_NE(run.out.find("Tuned on the test conditions: H∞ against the best of"),
            std::string::npos);
}

// An L_phi = "payload" design covers the payload range of the tuning conditions (what the
// designer was told), not the test's: tuned on [0, 0.6] kg and tested on [0, 2] kg, the design
// covers [0, 0.6] and the report says so.
TEST_F(SweepCli, APayloadDesignCoversTheTuningConditionsRange) {
  const std::string common =
      "[campaign]\nseed = 1\ntrials = 2\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
      "estimators = [\"hinf\", \"direct\"]\n[synthesis]\nL_phi = \"payload\"\n"
      "[uncertainty]\npayload_max = 2.0\n";
  const testing::CliRun tuned = run_hinfmc(
      "run " + write("tuned.toml", common + "[calibration]\nconditions = { payload_max = 0.6 }\n") +
      " --out " + path("tuned") + " --quiet");
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err;
  EXPECT_NE(slurp(path("tuned/report.md")).find("the payload range \\[0.000, 0.6000\\] kg"),
            std::string::npos)
      << slurp(path("tuned/report.md")).substr(0, 4000);
  const testing::CliRun test =
      run_hinfmc("run " + write("test.toml", common) + " --out " + path("test") + " --quiet");
  ASSERT_EQ(test.exit_code, 0) << test.err;
  EXPECT_NE(slurp(path("test/report.md")).find("the payload range \\[0.000, 2.000\\] kg"),
            std::string::npos);
}

}  // namespace
}  // namespace hinfmc::study
