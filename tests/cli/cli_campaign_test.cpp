// The campaign engine through the executable: bit-identical results for any thread count,
// shard split, MPI rank count and interruption; failures recorded; bad input refused.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/math/distributions/students_t.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "tests/support/cli_runner.hpp"
#include "tests/support/reseal.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

class CampaignCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_directory("campaign"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  /// Runs `arguments` and exports the campaign in `out`; returns the CSV text.
  std::string run_and_export(const std::string& arguments, const std::string& out) {
    const CliRun run = run_hinfmc(arguments);
    EXPECT_EQ(run.exit_code, 0) << arguments << "\n" << run.err;
    const CliRun exported = run_hinfmc("export " + out + " --csv " + out + "/export.csv");
    EXPECT_EQ(exported.exit_code, 0) << exported.err;
    return slurp(out + "/export.csv");
  }
  fs::path dir_;
};

std::string small_campaign() {
  // Multibody trials are ~40 ms each: keep them short with a 1 s user scenario.
  return "[campaign]\nname = \"small\"\nseed = 77\ntrials = 24\nblock_size = 5\n"
         "plants = [\"nlpv\", \"multibody\"]\nscenarios = [\"paper-1\", \"short\"]\n"
         "[scenario.short]\nbase = \"paper-2\"\nduration = 1.0\n";
}

TEST_F(CampaignCli, OnlyTheConfiguredEstimatorsAreStoredExportedAndReported) {
  const std::string base =
      "[campaign]\nname = \"one-estimator\"\nseed = 5\ntrials = 6\nplants = [\"nlpv\"]\n"
      "scenarios = [\"paper-1\"]\n";
  const std::string both = run_and_export(
      "run " + write("both.toml", base) + " --out " + path("both") + " --quiet", path("both"));
  const std::string hinf_only =
      run_and_export("run " + write("hinf.toml", base + "estimators = [\"hinf\"]\n") + " --out " +
                         path("hinf") + " --quiet",
                     path("hinf"));
  // Every metric row is H∞'s, and each equals the H∞ row of the two-estimator run bit for
  // bit: an estimator's numbers do not depend on which others run beside it.
  std::istringstream lines(hinf_only);
  std::string line, header;
  std::getline(lines, header);
  std::size_t rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_NE(line.find(",hinf,"), std::string::npos) << line;
    EXPECT_NE(both.find("\n" + line + "\n"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 6u * 4u);
  EXPECT_NE(both.find(",ekf,"), std::string::npos);

  const nlohmann::json summary = nlohmann::json::parse(slurp(path("hinf") + "/summary.json"));
  EXPECT_TRUE(summary["paired"].empty());
  EXPECT_EQ(summary["campaign"]["estimators"], nlohmann::json({"hinf"}));
  for (const auto& g : summary["groups"]) EXPECT_EQ(g["estimator"], "hinf");
  const std::string md = slurp(path("hinf") + "/report.md");
  EXPECT_NE(md.find("H∞"), std::string::npos);
  EXPECT_EQ(md.find("EKF"), std::string::npos);
  EXPECT_EQ(slurp(path("hinf") + "/tables.csv").find("ekf"), std::string::npos);
  for (const auto& entry : fs::directory_iterator(path("hinf") + "/fig")) {
    EXPECT_EQ(entry.path().filename().string().find("hist_diff"), std::string::npos);
    if (entry.path().extension() == ".csv" || entry.path().extension() == ".dat") {
      EXPECT_EQ(slurp(entry.path().string()).find("ekf"), std::string::npos) << entry.path();
    }
  }
  // An EKF-only campaign solves no LMI: its EKF rows equal the two-estimator run's, and it
  // runs where the H∞ design is infeasible (angles only with L_f = 1.289), which exits 3 with H∞.
  const std::string ekf_only =
      run_and_export("run " + write("ekf.toml", base + "estimators = [\"ekf\"]\n") + " --out " +
                         path("ekf") + " --quiet",
                     path("ekf"));
  std::istringstream ekf_lines(ekf_only);
  std::getline(ekf_lines, line);
  while (std::getline(ekf_lines, line)) EXPECT_NE(both.find("\n" + line + "\n"), std::string::npos);
  const std::string infeasible = "[synthesis]\nmeasure = \"angles\"\nL_f = 1.289\n";
  EXPECT_EQ(run_hinfmc("run " + write("inf.toml", base + infeasible) + " --out " + path("inf") +
                       " --quiet")
                .exit_code,
            3);
  EXPECT_EQ(
      run_hinfmc("run " + write("inf_ekf.toml", base + "estimators = [\"ekf\"]\n" + infeasible) +
                 " --out " + path("inf_ekf") + " --quiet")
          .exit_code,
      0);
  const std::string series = slurp(path("hinf") + "/fig/series_nlpv_paper-1_full.csv");
  EXPECT_EQ(series.substr(0, series.find('\n')), "t,x1,x2,x3,x4,hinf_x1,hinf_x2,hinf_x3,hinf_x4");
}

TEST_F(CampaignCli, HinfAndUkfAloneAreStoredAndReportedAsExactlyThoseTwo) {
  const std::string base =
      "[campaign]\nname = \"two\"\nseed = 5\ntrials = 6\nplants = [\"nlpv\"]\n"
      "scenarios = [\"paper-1\"]\n";
  // The four-estimator run has 12 trials: with 6, no exact Wilcoxon p (>= 2/2^6) survives
  // Holm's factor 20 (5 pairs x 4 states), so nothing could be called significant.
  std::string all_config = base;
  all_config.replace(all_config.find("trials = 6"), 10, "trials = 12");
  const std::string all = run_and_export(
      "run " + write("all.toml", all_config) + " --out " + path("all") + " --quiet", path("all"));
  const std::string two =
      run_and_export("run " + write("two.toml", base + "estimators = [\"hinf\", \"ukf\"]\n") +
                         " --out " + path("two") + " --quiet",
                     path("two"));
  std::istringstream lines(two);
  std::string line;
  std::getline(lines, line);
  std::size_t hinf_rows = 0, ukf_rows = 0;
  while (std::getline(lines, line)) {
    hinf_rows += line.find(",hinf,") != std::string::npos;
    ukf_rows += line.find(",ukf,") != std::string::npos;
    EXPECT_NE(all.find("\n" + line + "\n"), std::string::npos) << line;
  }
  EXPECT_EQ(hinf_rows, 6u * 4u);
  EXPECT_EQ(ukf_rows, 6u * 4u);
  for (const char* other : {",ekf,", ",direct,"}) EXPECT_NE(all.find(other), std::string::npos);

  const nlohmann::json summary = nlohmann::json::parse(slurp(path("two") + "/summary.json"));
  EXPECT_EQ(summary["campaign"]["estimators"], nlohmann::json({"hinf", "ukf"}));
  for (const auto& g : summary["groups"])
    EXPECT_TRUE(g["estimator"] == "hinf" || g["estimator"] == "ukf") << g.dump();
  for (const auto& p : summary["paired"]) {
    EXPECT_EQ(p["estimator"], "hinf");
    EXPECT_EQ(p["reference"], "ukf");
  }
  EXPECT_FALSE(summary["paired"].empty());
  const std::string md = slurp(path("two") + "/report.md");
  EXPECT_NE(md.find("UKF"), std::string::npos);
  EXPECT_EQ(md.find("EKF"), std::string::npos);
  EXPECT_NE(md.find("does not run the baseline"), std::string::npos);
  const std::string tables = slurp(path("two") + "/tables.csv");
  EXPECT_EQ(tables.find("ekf"), std::string::npos);
  EXPECT_EQ(tables.find("direct"), std::string::npos);
  EXPECT_NE(tables.find("ukf"), std::string::npos);
  const std::string series = slurp(path("two") + "/fig/series_nlpv_paper-1_full.csv");
  EXPECT_EQ(series.substr(0, series.find('\n')),
            "t,x1,x2,x3,x4,hinf_x1,hinf_x2,hinf_x3,hinf_x4,ukf_x1,ukf_x2,ukf_x3,ukf_x4");
  // The four-estimator run says in words which estimators lose to the trivial baseline.
  const std::string all_md = slurp(path("all") + "/report.md");
  EXPECT_NE(all_md.find("Against the trivial baseline"), std::string::npos);
  EXPECT_NE(all_md.find("LOSES to the baseline"), std::string::npos);
  // The findings' sentence ("H∞ (x1, x3) loses to direct", or "… lose to direct").
  EXPECT_TRUE(all_md.find(") loses to direct") != std::string::npos ||
              all_md.find(") lose to direct") != std::string::npos);
}

/// One column of the campaign row, read with SQLite directly.
std::string campaign_column(const std::string& database, const std::string& column) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(database.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* statement = nullptr;
  sqlite3_prepare_v2(db, ("SELECT " + column + " FROM campaign").c_str(), -1, &statement, nullptr);
  std::string value;
  if (sqlite3_step(statement) == SQLITE_ROW && sqlite3_column_text(statement, 0))
    value = reinterpret_cast<const char*>(sqlite3_column_text(statement, 0));
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return value;
}

/// The campaign's stored design list (design_json).
nlohmann::json stored_design(const std::string& database) {
  return nlohmann::json::parse(campaign_column(database, "design_json"));
}

TEST_F(CampaignCli, CalibrationTunesEveryAskingEstimatorByOneRuleAndStoresTheEvidence) {
  const std::string config =
      "[campaign]\nseed = 9\ntrials = 4\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
      "[hinf]\ntuning = \"calibrated\"\ndisk_radii = [0.5, 0.9]\nalphas = [0.0]\n"
      "noise_weights = [1.0, 10.0]\n[ekf]\nnoise = \"tuned\"\n[ukf]\nnoise = \"tuned\"\n"
      "[calibration]\ntrials = 3\nq_points = 5\n";
  const std::string first = run_and_export(
      "run " + write("cal.toml", config) + " --out " + path("cal") + " --quiet", path("cal"));
  const nlohmann::json design = stored_design(path("cal/results.sqlite"));
  ASSERT_TRUE(design.is_array());
  std::size_t designs = 0, records = 0;
  for (const auto& entry : design) {
    if (entry.contains("coverage")) continue;  // what coverage is judged against
    if (!entry.contains("calibration")) {
      ++designs;  // the chosen H∞ design of the case, certified
      EXPECT_EQ(entry["certified"], true);
      EXPECT_EQ(entry["scenario"], "paper-1");
      EXPECT_LT(entry["current_form_bound"].get<double>(), 1.0);
      continue;
    }
    ++records;
    const auto& record = entry["calibration"];
    EXPECT_EQ(record["trials"], 3);
    EXPECT_GE(record["first_trial_index"].get<std::uint64_t>(), std::uint64_t{1} << 62);
    for (const char* estimator : {"hinf", "ekf", "ukf"}) {
      ASSERT_TRUE(record.contains(estimator)) << estimator;
      const auto& candidates = record[estimator]["candidates"];
      // The grid's points, then those beyond an edge the optimum sat on (and, for the
      // observer, the points without a certified design, listed as such).
      // Every grid point is listed: the observer's 2 × 2 designs (a candidate or not
      // certified), the filters' 5 values of q_d.
      EXPECT_GE(candidates.size(), std::string(estimator) == "hinf" ? 4u : 5u);
      if (std::string(estimator) != "hinf") {
        EXPECT_EQ(record[estimator]["grid_candidates"].get<std::size_t>(), 5u);
      }
      std::size_t uncertified = 0;
      for (const auto& c : candidates) uncertified += c.contains("certified");
      EXPECT_EQ(candidates.size() - uncertified,
                record[estimator]["grid_candidates"].get<std::size_t>() +
                    record[estimator]["extended_candidates"].get<std::size_t>());
      EXPECT_FALSE(record[estimator]["at_grid_edge"].get<bool>() &&
                   record[estimator]["grid_edges"].empty());
      // The chosen candidate has the smallest criterion of those that did not diverge, up to
      // a tie (within 0.1 %, which goes to the candidate tried first).
      double smallest = INFINITY;
      for (const auto& c : candidates)
        if (c["criterion"].is_number()) smallest = std::min(smallest, c["criterion"].get<double>());
      const double chosen = record[estimator]["chosen"]["criterion"].get<double>();
      EXPECT_GE(chosen, smallest) << estimator;
      EXPECT_LE(chosen, smallest / (1 - 1e-3)) << estimator;
    }
  }
  EXPECT_EQ(designs, 1u);
  EXPECT_EQ(records, 1u);
  // Calibration is seeded like the trials: a second run gives the same rows bit for bit.
  EXPECT_EQ(run_and_export("run " + path("cal.toml") + " --out " + path("cal2") + " --quiet",
                           path("cal2")),
            first);
  const std::string md = slurp(path("cal") + "/report.md");
  EXPECT_NE(md.find("## Calibration"), std::string::npos);
  EXPECT_NE(md.find("(calibrated)"), std::string::npos);
}

TEST_F(CampaignCli, ExportIsByteIdenticalForThreadsShardsMpiAndResume) {
  const std::string campaign = write("small.toml", small_campaign());
  const std::string one = run_and_export(
      "run " + campaign + " --out " + path("t1") + " --threads 1 --quiet", path("t1"));
  ASSERT_GT(std::count(one.begin(), one.end(), '\n'), 24 * 4 * 8);
  EXPECT_EQ(run_and_export("run " + campaign + " --out " + path("t2") + " --threads 2 --quiet",
                           path("t2")),
            one);

  // Two shards, merged.
  for (const char* shard : {"0/2", "1/2"}) {
    const CliRun run =
        run_hinfmc("run " + campaign + " --out " + path(std::string("s") + shard[0]) + " --shard " +
                   shard + " --quiet");
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  EXPECT_EQ(run_and_export("merge --out " + path("merged") + " " + path("s0") + " " + path("s1"),
                           path("merged")),
            one);
  const auto merged_summary = nlohmann::json::parse(slurp(path("merged/summary.json")));
  const auto direct_summary = nlohmann::json::parse(slurp(path("t1/summary.json")));
  EXPECT_EQ(merged_summary["groups"], direct_summary["groups"]);
  EXPECT_EQ(merged_summary["paired"], direct_summary["paired"]);
  // A merge must hold the whole campaign: one shard alone, or shards with a gap, are refused
  // (they were marked finished and reported a range they did not hold), and so is a
  // directory that already holds a campaign.
  ASSERT_EQ(
      run_hinfmc("run " + campaign + " --out " + path("t0of3") + " --shard 0/3 --quiet").exit_code,
      0);
  ASSERT_EQ(
      run_hinfmc("run " + campaign + " --out " + path("t2of3") + " --shard 2/3 --quiet").exit_code,
      0);
  const std::vector<std::pair<std::string, std::string>> refused = {
      {path("s0"), "trials 12..23 of the campaign's 24 are in no shard given"},
      {path("t0of3") + " " + path("t2of3"), "trials 8..15 of the campaign's 24"},
  };
  for (const auto& [inputs, message] : refused) {
    const CliRun run = run_hinfmc("merge --out " + path("partial") + " " + inputs);
    EXPECT_EQ(run.exit_code, 2) << inputs << run.err;
    EXPECT_NE(run.err.find(message), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(path("partial/results.sqlite")));
  }
  const std::string merged_before = slurp(path("merged/results.sqlite"));
  const CliRun again =
      run_hinfmc("merge --out " + path("merged") + " " + path("s0") + " " + path("s1"));
  EXPECT_EQ(again.exit_code, 2) << again.err;
  EXPECT_NE(again.err.find("already holds a campaign"), std::string::npos) << again.err;
  EXPECT_EQ(again.err.find("--resume"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(path("merged/results.sqlite")), merged_before);

  // Resume after a partial run: a shorter first run (the trial count is part of the
  // configuration, so the partial run is made by a shard that stops early is not allowed;
  // instead interrupt with SIGINT, which commits finished blocks).
  const std::string script =
      "sh -c '" + std::string(HINFMC_EXECUTABLE) + " run " + campaign + " --out " + path("r") +
      " --threads 1 --quiet & pid=$!; while [ ! -s " + path("r/results.sqlite") +
      " ]; do sleep 0.02; done; sleep 0.3; "
      "kill -INT $pid; wait $pid; echo $? > " +
      path("r_code") + "'";
  ASSERT_EQ(std::system(script.c_str()), 0);
  const std::string code = slurp(path("r_code"));
  EXPECT_TRUE(code == "130\n" || code == "0\n") << code;
  EXPECT_EQ(
      run_and_export("run " + campaign + " --out " + path("r") + " --resume --quiet", path("r")),
      one);

  // MPI ranks (when built with OpenMPI and mpirun is present).
  if (std::system("command -v mpirun >/dev/null 2>&1") == 0) {
    const std::string mpi = "mpirun --allow-run-as-root --oversubscribe -n 2 " +
                            std::string(HINFMC_EXECUTABLE) + " run " + campaign + " --out " +
                            path("m") + " --threads 1 --quiet > " + path("m.log") + " 2>&1";
    ASSERT_EQ(std::system(mpi.c_str()), 0) << slurp(path("m.log"));
    const CliRun exported = run_hinfmc("export " + path("m") + " --csv " + path("m.csv"));
    ASSERT_EQ(exported.exit_code, 0) << exported.err;
    EXPECT_EQ(slurp(path("m.csv")), one);
  }
}

TEST_F(CampaignCli, SigkillAtARandomPointThenResumeEqualsTheUninterruptedRun) {
  const std::string campaign = write(
      "long.toml", "[campaign]\nseed = 5\ntrials = 2000\nblock_size = 4\nplants = [\"nlpv\"]\n");
  const std::string reference =
      run_and_export("run " + campaign + " --out " + path("ref") + " --quiet", path("ref"));
  std::random_device device;
  const double delay = std::uniform_real_distribution<double>(0.2, 1.2)(device);
  std::printf("SIGKILL after %.2f s\n", delay);
  const std::string script = "sh -c '" + std::string(HINFMC_EXECUTABLE) + " run " + campaign +
                             " --out " + path("k") + " --quiet & pid=$!; while [ ! -s " +
                             path("k/results.sqlite") + " ]; do sleep 0.02; done; sleep " +
                             std::to_string(delay) + "; kill -KILL $pid; wait $pid; true'";
  ASSERT_EQ(std::system(script.c_str()), 0);
  ASSERT_TRUE(fs::exists(path("k/results.sqlite")));
  EXPECT_EQ(
      run_and_export("run " + campaign + " --out " + path("k") + " --resume --quiet", path("k")),
      reference);
}

/// Runs `command` (a shell command line starting `run … --out out`) in the background,
/// waits until its database exists plus `delay` seconds, sends `signal` to the processes
/// whose command line starts with `pattern` (so never the shell), and returns the command's
/// exit code.
int signal_mid_run(const std::string& command, const std::string& out, const std::string& signal,
                   const std::string& pattern, double delay) {
  const std::string script =
      "sh -c '" + command + " & pid=$!; while kill -0 $pid 2>/dev/null && [ ! -s " + out +
      "/results.sqlite ]; do sleep 0.02; done; sleep " + std::to_string(delay) + "; pkill -" +
      signal + " -f \"^" + pattern + "\"; wait $pid; exit $?'";
  const int status = std::system(script.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::int64_t committed_in_message(const std::string& log) {
  const std::size_t at = log.find("interrupted; ");
  return at == std::string::npos ? -1 : std::stoll(log.substr(at + 13));
}

TEST_F(CampaignCli, ASignalMidBlockStopsWithinATrialUnderMpiTooAndResumeEqualsTheFullRun) {
  // One block of 3000 trials: before the fix a signal waited for the whole block and the run
  // exited 0 as if complete.
  const auto text = [](int block_size) {
    return "[campaign]\nseed = 9\ntrials = 3000\nblock_size = " + std::to_string(block_size) +
           "\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\nestimators = [\"hinf\", \"ekf\"]\n";
  };
  const std::string campaign = write("one_block.toml", text(3000));
  const std::string reference =
      run_and_export("run " + campaign + " --out " + path("ref") + " --quiet", path("ref"));
  const std::string exe = HINFMC_EXECUTABLE;
  const std::string command =
      exe + " run " + campaign + " --out " + path("s") + " --threads 1 --quiet 2> " + path("s.log");
  EXPECT_EQ(signal_mid_run(command, path("s"), "INT", exe + " run " + campaign, 0.3), 130);
  const std::string log = slurp(path("s.log"));
  const std::int64_t committed = committed_in_message(log);
  EXPECT_GT(committed, 0) << log;
  EXPECT_LT(committed, 3000) << log;
  EXPECT_NE(log.find("continue with: hinfmc run " + campaign + " --out " + path("s") + " --resume"),
            std::string::npos)
      << log;
  const auto summary = nlohmann::json::parse(slurp(path("s/summary.json")));
  EXPECT_EQ(summary["campaign"]["trials_stored"].get<std::int64_t>(), committed);
  EXPECT_TRUE(run_and_export("run " + campaign + " --out " + path("s") + " --resume --quiet",
                             path("s")) == reference);
  // Resuming the finished campaign runs nothing and keeps its finish time (it was rewritten).
  const std::string finished_at = campaign_column(path("s/results.sqlite"), "finished_at");
  ASSERT_FALSE(finished_at.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  EXPECT_EQ(run_hinfmc("run " + campaign + " --out " + path("s") + " --resume --quiet").exit_code,
            0);
  EXPECT_EQ(campaign_column(path("s/results.sqlite"), "finished_at"), finished_at);

  if (!HINFMC_TESTS_WITH_MPI || std::system("command -v mpirun >/dev/null 2>&1") != 0) return;
  // Under mpirun, smaller blocks so that both ranks own some. Signalled as Slurm does (every
  // rank gets SIGTERM): each rank stops within a trial and exits 130, which mpirun returns.
  // Before the fix: exit 1, no message, no summary.
  const std::string blocks = write("blocks.toml", text(100));
  const std::string mpirun = "mpirun --allow-run-as-root --oversubscribe -n 2 ";
  const std::string ranks = exe + " run " + blocks + " --out " + path("m");
  EXPECT_EQ(signal_mid_run(mpirun + ranks + " --threads 1 --quiet 2> " + path("m.log"), path("m"),
                           "TERM", ranks, 0.5),
            130);
  const std::string mpi_log = slurp(path("m.log"));
  EXPECT_GT(committed_in_message(mpi_log), 0) << mpi_log;
  EXPECT_NE(mpi_log.find("--resume"), std::string::npos) << mpi_log;
  EXPECT_TRUE(fs::exists(path("m/summary.json"))) << mpi_log;
  ASSERT_EQ(std::system((mpirun + ranks + " --threads 1 --resume --quiet").c_str()), 0);
  EXPECT_EQ(run_hinfmc("export " + path("m") + " --csv " + path("m.csv")).exit_code, 0);
  EXPECT_TRUE(slurp(path("m.csv")) == reference);
  // SIGTERM to mpirun itself (what Ctrl-C amounts to): mpirun forwards it, exits 1 of its
  // own accord and kills the ranks a second later; whether rank 0's message still passes
  // through mpirun's output forwarding is up to mpirun, so only the data is checked: what was
  // committed is intact and resumes to the full run.
  const std::string ranks2 = exe + " run " + blocks + " --out " + path("m2");
  signal_mid_run(mpirun + ranks2 + " --threads 1 --quiet 2> " + path("m2.log"), path("m2"), "TERM",
                 "mpirun .*" + path("m2"), 0.5);
  EXPECT_TRUE(run_and_export("run " + blocks + " --out " + path("m2") + " --resume --quiet",
                             path("m2")) == reference);
}

TEST_F(CampaignCli, OneWriterPerCampaignDirectory) {
  // Before the fix a second --resume raced the first and failed with "UNIQUE constraint
  // failed … continue with --resume" (data intact, message wrong).
  const std::string campaign =
      write("slow.toml",
            "[campaign]\nseed = 4\ntrials = 4000\nblock_size = 50\nplants = [\"nlpv\"]\n"
            "scenarios = [\"paper-1\"]\nestimators = [\"hinf\", \"ekf\"]\n");
  const std::string exe = HINFMC_EXECUTABLE;
  const std::string first =
      exe + " run " + campaign + " --out " + path("c") + " --threads 1 --quiet";
  const std::string script =
      "sh -c '" + first + " & pid=$!; while kill -0 $pid 2>/dev/null && [ ! -s " +
      path("c/results.sqlite") + " ]; do sleep 0.02; done; " + exe + " run " + campaign +
      " --out " + path("c") + " --resume --quiet 2> " + path("second.log") + "; echo $? > " +
      path("second.code") + "; wait $pid'";
  ASSERT_EQ(std::system(script.c_str()), 0);
  EXPECT_EQ(slurp(path("second.code")), "2\n");
  const std::string log = slurp(path("second.log"));
  EXPECT_EQ(count_lines(log), 1) << log;
  EXPECT_NE(log.find("another hinfmc process (pid "), std::string::npos) << log;
  // The first writer finished undisturbed, and the lock went with it.
  const auto summary = nlohmann::json::parse(slurp(path("c/summary.json")));
  EXPECT_EQ(summary["campaign"]["trials_stored"], 4000);
  EXPECT_EQ(run_hinfmc("run " + campaign + " --out " + path("c") + " --resume --quiet").exit_code,
            0);
}

TEST_F(CampaignCli, AnInterruptedReproductionExits130WritesNoReportAndResumes) {
  // Before the fix: exit 0, the second campaign ran anyway, the report claimed the full
  // trial count, and a rerun was refused with no --resume to offer.
  const std::string exe = HINFMC_EXECUTABLE, out = path("r");
  const std::string reproduce = exe + " reproduce --out " + out + " --trials 1000";
  EXPECT_EQ(signal_mid_run(reproduce + " 2> " + path("r.log"), out + "/paper-faithful", "INT",
                           reproduce, 0.3),
            130);
  const std::string log = slurp(path("r.log"));
  const std::int64_t committed = committed_in_message(log);
  EXPECT_GE(committed, 0) << log;
  EXPECT_LT(committed, 1000) << log;
  EXPECT_NE(
      log.find("continue with: hinfmc reproduce --out " + out + " --trials 1000 --seed 1 --resume"),
      std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(out + "/reproduction.md"));
  EXPECT_FALSE(fs::exists(out + "/rigorous"));
  const CliRun again = run_hinfmc("reproduce --out " + out + " --trials 1000");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("continue it with --resume"), std::string::npos) << again.err;
  const CliRun other = run_hinfmc("reproduce --out " + out + " --trials 500 --resume");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("different configuration"), std::string::npos) << other.err;
  const CliRun resumed = run_hinfmc("reproduce --out " + out + " --trials 1000 --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  for (const char* campaign : {"paper-faithful", "rigorous"}) {
    const auto summary = nlohmann::json::parse(slurp(out + "/" + campaign + "/summary.json"));
    EXPECT_EQ(summary["campaign"]["trials_stored"], 1000) << campaign;
  }
  EXPECT_TRUE(fs::exists(out + "/reproduction.md"));
  const CliRun nothing = run_hinfmc("reproduce --out " + path("none") + " --resume");
  EXPECT_EQ(nothing.exit_code, 2);
  EXPECT_FALSE(fs::exists(path("none")));
}

TEST_F(CampaignCli, FailingAndDivergingTrialsAreRecordedAndTheCampaignCompletes) {
  // The plant leaving its envelope fails the trial with that reason, whoever would have
  // been blamed: 'wild' starts beyond it, 'big' drives the arm out of it (before the fix its
  // estimators were marked diverged, or not, and a clipped EKF kept an RMSE of 1e124).
  // 'noisy': a sensor so noisy that estimates leave the threshold while the arm stays in
  // its envelope, which is an estimator's divergence.
  const std::string campaign =
      write("faults.toml",
            "[campaign]\ntrials = 4\nplants = [\"nlpv\"]\n"
            "scenarios = [\"wild\", \"big\", \"noisy\", \"paper-1\"]\n"
            "[scenario.wild]\nx0 = [1e308, 1e308, 1e308, 1e308]\nduration = 1.0\n"
            "[scenario.big]\ninput_amplitude = 3e3\nduration = 2.0\n"
            "[scenario.noisy]\nmeasurement_noise = 1e5\nduration = 1.0\n");
  const std::string csv =
      run_and_export("run " + campaign + " --out " + path("f") + " --quiet", path("f"));
  const auto summary = nlohmann::json::parse(slurp(path("f/summary.json")));
  EXPECT_EQ(summary["failures"]["failed_trials"], 8);
  ASSERT_FALSE(summary["failures"]["reasons"].empty());
  for (const auto& reason : summary["failures"]["reasons"])
    EXPECT_NE(reason["reason"].get<std::string>().find(" its envelope: |x"), std::string::npos)
        << reason;
  int diverged_noisy = 0;
  for (const auto& d : summary["failures"]["diverged"]) {
    if (d["scenario"] == "big") {
      EXPECT_EQ(d["diverged_trials"], 0) << d;
    }
    if (d["scenario"] == "noisy") diverged_noisy += d["diverged_trials"].get<int>();
  }
  EXPECT_GT(diverged_noisy, 0);
  EXPECT_NE(csv.find(",wild,full,failed,"), std::string::npos);
  EXPECT_NE(csv.find(",big,full,failed,"), std::string::npos);
  EXPECT_EQ(csv.find(",noisy,full,failed,"), std::string::npos);
  EXPECT_NE(csv.find(",paper-1,full,ok,"), std::string::npos);
}

/// Splits a CSV line.
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

double type7(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (v.size() - 1) * p;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  return lo + 1 < v.size() ? v[lo] + (h - lo) * (v[lo + 1] - v[lo]) : v[lo];
}

TEST_F(CampaignCli, SummaryStatisticsMatchAnIndependentComputationFromTheExport) {
  const std::string campaign =
      write("stats.toml", "[campaign]\nseed = 3\ntrials = 40\nplants = [\"nlpv\"]\n");
  const std::string csv =
      run_and_export("run " + campaign + " --out " + path("s") + " --quiet", path("s"));
  const auto summary = nlohmann::json::parse(slurp(path("s/summary.json")));
  // Column values per (scenario, estimator, state) from the export.
  std::map<std::string, std::vector<double>> rmse;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const auto c = cells(line);
    rmse[c[2] + "/" + c[10] + "/" + c[11]].push_back(std::stod(c[12]));
  }
  int checked = 0;
  for (const auto& g : summary["groups"]) {
    if (g["metric"] != "steady_rmse") continue;
    const auto& v =
        rmse[g["scenario"].get<std::string>() + "/" + g["estimator"].get<std::string>() + "/" +
             std::to_string(g["state"].get<int>())];
    ASSERT_EQ(g["n"].get<std::size_t>(), v.size());
    double mean = 0;
    for (double x : v) mean += x / v.size();
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    const double sd = std::sqrt(ss / (v.size() - 1));
    const double t = boost::math::quantile(boost::math::students_t(v.size() - 1.0), 0.975);
    EXPECT_NEAR(g["mean"].get<double>(), mean, 1e-12 * std::abs(mean));
    EXPECT_NEAR(g["std"].get<double>(), sd, 1e-10 * sd);
    EXPECT_NEAR(g["ci95"].get<double>(), t * sd / std::sqrt(v.size()), 1e-10 * sd);
    EXPECT_EQ(g["min"].get<double>(), *std::min_element(v.begin(), v.end()));
    EXPECT_EQ(g["max"].get<double>(), *std::max_element(v.begin(), v.end()));
    EXPECT_NEAR(g["median"].get<double>(), type7(v, 0.5), 1e-15);
    EXPECT_NEAR(g["p05"].get<double>(), type7(v, 0.05), 1e-15);
    EXPECT_NEAR(g["p95"].get<double>(), type7(v, 0.95), 1e-15);
    ++checked;
  }
  EXPECT_EQ(checked, 2 * 4 * 4);  // scenarios × the four default estimators × states
  int pairs = 0;
  for (const auto& p : summary["paired"]) {
    if (p["metric"] != "steady_rmse") continue;
    ++pairs;
    const std::string key = p["scenario"].get<std::string>() + "/";
    const std::string state = "/" + std::to_string(p["state"].get<int>());
    const auto& h = rmse[key + p["estimator"].get<std::string>() + state];
    const auto& e = rmse[key + p["reference"].get<std::string>() + state];
    ASSERT_EQ(h.size(), e.size());
    double wins = 0, diff = 0;
    for (std::size_t i = 0; i < h.size(); ++i) {
      wins += h[i] < e[i] ? 1 : h[i] == e[i] ? 0.5 : 0;
      diff += (h[i] - e[i]) / h.size();
    }
    EXPECT_NEAR(p["win_rate"].get<double>(), wins / h.size(), 1e-15);
    EXPECT_NEAR(p["mean_diff"].get<double>(), diff, 1e-12 * std::abs(diff));
  }
  // hinf against ekf, ukf and direct; ekf and ukf against the baseline direct.
  EXPECT_EQ(pairs, 2 * 5 * 4);
}

struct BadCampaign {
  const char* name;
  const char* file;   // campaign text ({} = none)
  const char* extra;  // extra arguments
  const char* named;  // the message must mention this
};

class CampaignBadInput : public CampaignCli, public ::testing::WithParamInterface<BadCampaign> {};

TEST_P(CampaignBadInput, ExitsTwoWithOneLineAndLeavesExistingResultsAlone) {
  // An existing, finished campaign that must come out unchanged.
  const std::string good = write("good.toml", "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\n");
  ASSERT_EQ(run_hinfmc("run " + good + " --out " + path("existing") + " --quiet").exit_code, 0);
  const std::string before = slurp(path("existing/results.sqlite"));
  std::string arguments = "run ";
  if (std::string(GetParam().file) != "{}") arguments += write("bad.toml", GetParam().file) + " ";
  arguments += GetParam().extra;
  for (std::size_t at; (at = arguments.find("{dir}")) != std::string::npos;)
    arguments.replace(at, 5, dir_.string());
  const CliRun run = run_hinfmc(arguments);
  EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.err;
  EXPECT_EQ(count_lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(GetParam().named), std::string::npos) << run.err;
  EXPECT_EQ(slurp(path("existing/results.sqlite")), before);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CampaignBadInput,
    ::testing::Values(
        BadCampaign{"malformed", "[campaign\ntrials = 3\n", "--out {dir}/x", "bad.toml:1"},
        BadCampaign{"unknown_key", "[campaign]\ntrails = 3\n", "--out {dir}/x",
                    "trails: unknown key"},
        BadCampaign{"wrong_type", "[campaign]\ntrials = \"many\"\n", "--out {dir}/x", "trials"},
        BadCampaign{"zero_trials", "[campaign]\ntrials = 0\n", "--out {dir}/x", "trials"},
        BadCampaign{"negative_trials", "[campaign]\ntrials = -5\n", "--out {dir}/x", "trials"},
        BadCampaign{"huge_trials", "[campaign]\ntrials = 99999999999\n", "--out {dir}/x", "trials"},
        BadCampaign{"unknown_plant", "[campaign]\nplants = [\"rigid\"]\n", "--out {dir}/x",
                    "plants"},
        BadCampaign{"unknown_scenario", "[campaign]\nscenarios = [\"paper-9\"]\n", "--out {dir}/x",
                    "paper-9"},
        BadCampaign{"cli_trials", "{}", "--trials 0 --out {dir}/x", "--trials"},
        BadCampaign{"cli_threads", "{}", "--threads two --out {dir}/x", "--threads"},
        BadCampaign{"cli_shard", "{}", "--shard 2/2 --out {dir}/x", "--shard"},
        BadCampaign{"existing_out", "{}", "--out {dir}/existing", "already exists"},
        BadCampaign{"unwritable", "{}", "--out /proc/hinfmc", "--out"},
        BadCampaign{"resume_missing", "{}", "--resume --out {dir}/nothing", "--resume"},
        BadCampaign{"resume_mismatch", "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\nseed = 9\n",
                    "--resume --out {dir}/existing", "different configuration"}),
    [](const ::testing::TestParamInfo<BadCampaign>& test) { return std::string(test.param.name); });

TEST_F(CampaignCli, ACampaignOfAnEarlierVersionResumesWhereItsSettingsStillHold) {
  // Before rk4 (issue 15) the stored configuration had no simulation.multibody_steps and the
  // default multibody integrator was rk-merson. Such a campaign, made here by removing the
  // key and the last two trials, resumes under a file that names rk-merson; under today's
  // default it is refused, naming the setting that differs.
  const std::string merson = write(
      "merson.toml",
      "[campaign]\ntrials = 4\nblock_size = 2\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
      "[simulation]\nmultibody_integrator = \"rk-merson\"\n");
  ASSERT_EQ(run_hinfmc("run " + merson + " --out " + path("old") + " --quiet").exit_code, 0);
  const std::string db = path("old/results.sqlite");
  ASSERT_EQ(std::system(("sqlite3 " + db +
                         " \"UPDATE campaign SET finished_at = NULL, config_json = "
                         "json_remove(config_json, '$.simulation.multibody_steps'); DELETE FROM "
                         "trials WHERE trial >= 2; DELETE FROM metrics WHERE trial >= 2;\"")
                            .c_str()),
            0);
  reseal(db);
  const std::string today = write("today.toml",
                                  "[campaign]\ntrials = 4\nblock_size = 2\nplants = [\"nlpv\"]\n"
                                  "scenarios = [\"paper-1\"]\n");
  const std::string before = slurp(db);
  const CliRun refused = run_hinfmc("run " + today + " --resume --out " + path("old"));
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_EQ(count_lines(refused.err), 1) << refused.err;
  EXPECT_NE(refused.err.find("different configuration (simulation.multibody_integrator: "
                             "\"rk-merson\" in the stored campaign, \"rk4\" in this run)"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(slurp(db), before);
  const CliRun resumed =
      run_hinfmc("run " + merson + " --resume --out " + path("old") + " --quiet");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  ASSERT_EQ(run_hinfmc("run " + merson + " --out " + path("whole") + " --quiet").exit_code, 0);
  const CliRun a = run_hinfmc("export " + path("old") + " --csv " + path("old.csv"));
  const CliRun b = run_hinfmc("export " + path("whole") + " --csv " + path("whole.csv"));
  ASSERT_EQ(a.exit_code, 0);
  ASSERT_EQ(b.exit_code, 0);
  EXPECT_EQ(slurp(path("old.csv")), slurp(path("whole.csv")));
}

TEST_F(CampaignCli, CorruptOrForeignDatabaseOnResumeIsRefusedUntouched) {
  fs::create_directories(path("foreign"));
  ASSERT_EQ(std::system(("sqlite3 " + path("foreign/results.sqlite") +
                         " 'CREATE TABLE t(x); INSERT INTO t VALUES (1);'")
                            .c_str()),
            0);
  fs::create_directories(path("garbage"));
  std::ofstream(path("garbage/results.sqlite")) << std::string(4096, 'x');
  const std::string good = write("good.toml", "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\n");
  ASSERT_EQ(run_hinfmc("run " + good + " --out " + path("cut") + " --quiet").exit_code, 0);
  fs::resize_file(path("cut/results.sqlite"), fs::file_size(path("cut/results.sqlite")) / 2);
  for (const char* dir : {"foreign", "garbage", "cut"}) {
    const std::string db = path(std::string(dir) + "/results.sqlite");
    const std::string before = slurp(db);
    const CliRun run = run_hinfmc("run " + good + " --resume --out " + path(dir));
    EXPECT_EQ(run.exit_code, 2) << dir << ": " << run.err;
    EXPECT_EQ(count_lines(run.err), 1) << run.err;
    EXPECT_NE(run.err.find("results.sqlite"), std::string::npos) << run.err;
    EXPECT_EQ(slurp(db), before) << dir;
  }
}

TEST_F(CampaignCli, ReadersRollBackTheJournalOfAnInterruptedTransaction) {
  // A process that dies inside a write transaction leaves a hot journal (a killed run, or a
  // commit that failed on a locked directory). Readers (export, report) open read-only, which
  // cannot roll it back; they must recover the last committed state, not call the file
  // "not an SQLite database".
  const std::string config = write("c.toml", "[campaign]\ntrials = 6\nplants = [\"nlpv\"]\n");
  const std::string committed =
      run_and_export("run " + config + " --out " + path("run") + " --quiet", path("run"));
  const std::string db = path("run/results.sqlite");
  const std::string before = slurp(db);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    sqlite3* handle = nullptr;
    if (sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK ||
        sqlite3_exec(
            handle,
            "PRAGMA cache_size = 1; BEGIN IMMEDIATE; DELETE FROM metrics; DELETE FROM trials;",
            nullptr, nullptr, nullptr) != SQLITE_OK)
      ::_exit(1);
    ::_exit(0);  // dies inside the transaction, like a SIGKILL
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // The child's deletions reached the database file (cache_size = 1 spills them), so only the
  // rollback can bring the committed rows back.
  EXPECT_NE(slurp(db), before);
  {  // the journal is hot: a plain read-only connection cannot read past it
    sqlite3* handle = nullptr;
    ASSERT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    EXPECT_NE(sqlite3_exec(handle, "SELECT COUNT(*) FROM trials", nullptr, nullptr, nullptr),
              SQLITE_OK);
    EXPECT_EQ(sqlite3_extended_errcode(handle), SQLITE_READONLY_ROLLBACK);
    sqlite3_close(handle);
  }
  // With the directory locked (chattr +i binds root too) the rollback cannot delete the
  // journal: exit 2 with the advice, and the rows come back once the directory is writable.
  const std::string lock = "chattr +i " + path("run") + " 2>/dev/null";
  if (std::system(lock.c_str()) == 0) {
    const CliRun locked = run_hinfmc("export " + path("run") + " --csv " + path("locked.csv"));
    ASSERT_EQ(std::system(("chattr -i " + path("run")).c_str()), 0);
    EXPECT_EQ(locked.exit_code, 2) << locked.err;
    EXPECT_EQ(count_lines(locked.err), 1) << locked.err;
    EXPECT_NE(locked.err.find("interrupted transaction's journal"), std::string::npos)
        << locked.err;
  }
  const CliRun exported = run_hinfmc("export " + path("run") + " --csv " + path("after.csv"));
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(slurp(path("after.csv")), committed);
  EXPECT_FALSE(fs::exists(db + "-journal"));
}

}  // namespace
}  // namespace hinfmc::testing
