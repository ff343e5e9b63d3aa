// hinfmc regress against the stored baselines in tests/baselines/, and its drift detection;
// baselines that are not what they claim; export and --write-baseline of unfinished campaigns.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "tests/support/cli_runner.hpp"
#include "tests/support/reseal.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

class RegressCli : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override { dir_ = scratch_directory(std::string("regress_") + GetParam()); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string baseline() const {
    return std::string(HINFMC_SOURCE_DIR) + "/tests/baselines/" + GetParam() + ".baseline.json";
  }
  std::string campaign() const {
    return std::string(HINFMC_SOURCE_DIR) + "/tests/baselines/" + GetParam() + ".toml";
  }
  fs::path dir_;
};

TEST_P(RegressCli, UnchangedTreeMatchesTheStoredBaseline) {
  const std::string out = (dir_ / "run").string();
  const CliRun run = run_hinfmc("run " + campaign() + " --out " + out + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const CliRun regress = run_hinfmc("regress " + out + " --baseline " + baseline());
  EXPECT_EQ(regress.exit_code, 0) << regress.out << regress.err;

  // Perturb one stored per-trial value by 1e-6 relative (> rtol 1e-9): exit 1, naming it.
  auto perturbed = nlohmann::ordered_json::parse(slurp(baseline()));
  auto& row = perturbed["rows"][3];
  row[10] = row[10].get<double>() * (1 + 1e-6);  // steady_rmse (row_columns)
  const std::string changed = (dir_ / "perturbed.json").string();
  std::ofstream(changed) << perturbed.dump();
  const CliRun drift = run_hinfmc("regress " + out + " --baseline " + changed);
  EXPECT_EQ(drift.exit_code, 1) << drift.out << drift.err;
  ASSERT_EQ(perturbed["row_columns"][10], "steady_rmse");
  const std::string named = "trial " + row[0].dump() + " " + row[1].get<std::string>() + "/" +
                            row[2].get<std::string>() + "/" + row[3].get<std::string>() + " " +
                            row[5].get<std::string>() + " x" + row[6].dump() + " steady_rmse";
  EXPECT_NE(drift.out.find(named), std::string::npos) << drift.out;
  EXPECT_EQ(count_lines(drift.err), 1);
  // Within a looser tolerance the same perturbation passes.
  EXPECT_EQ(run_hinfmc("regress " + out + " --baseline " + changed + " --rtol 1e-5").exit_code, 0);

  // Bad input: exit 2 with one line.
  std::ofstream((dir_ / "junk.json").string()) << "{ not json";
  std::ofstream((dir_ / "other.json").string()) << "{\"format\": \"something-else\"}";
  // Baselines of the right format but the wrong shape: a short row, an empty summary cell,
  // a summary that is not an object, no configuration.
  auto malformed = [&](const std::string& name, auto&& change) {
    auto json = nlohmann::ordered_json::parse(slurp(baseline()));
    change(json);
    std::ofstream((dir_ / name).string()) << json.dump();
    return "regress " + out + " --baseline " + (dir_ / name).string();
  };
  const std::string short_row = malformed("short.json", [](auto& j) {
    j["rows"][2] = nlohmann::ordered_json::array({1, 2});
  });
  const std::string empty_cell = malformed(
      "cell.json", [](auto& j) { j["summary"]["groups"][0] = nlohmann::ordered_json::object(); });
  const std::string scalar_summary = malformed("scalar.json", [](auto& j) { j["summary"] = 3; });
  const std::string no_config = malformed("noconfig.json", [](auto& j) { j.erase("config"); });
  for (const std::string& arguments :
       {short_row, empty_cell, scalar_summary, no_config,
        "regress " + out + " --baseline " + (dir_ / "missing.json").string(),
        "regress " + out + " --baseline " + (dir_ / "junk.json").string(),
        "regress " + out + " --baseline " + (dir_ / "other.json").string(),
        "regress " + out + " --baseline " + baseline() + " --rtol -1",
        "regress " + (dir_ / "nowhere").string() + " --baseline " + baseline(), "regress " + out}) {
    const CliRun bad = run_hinfmc(arguments);
    EXPECT_EQ(bad.exit_code, 2) << arguments << ": " << bad.err;
    EXPECT_EQ(count_lines(bad.err), 1) << bad.err;
  }
}

INSTANTIATE_TEST_SUITE_P(Baselines, RegressCli, ::testing::Values("nlpv", "multibody"));

using Json = nlohmann::ordered_json;

/// `arguments` as run_hinfmc() runs them, its standard input fed by the shell command `input`
/// when given, within two minutes and 2 GB of address space: an executable that hangs or grows
/// without end fails the test instead of stalling it.
CliRun run_bounded(const std::string& arguments, const std::string& input = "") {
  const fs::path out = temporary_file(), err = temporary_file();
  const std::string command = "sh -c 'ulimit -v 2000000; " + (input.empty() ? "" : input + " | ") +
                              "timeout 120 " + HINFMC_EXECUTABLE + " " + arguments + "' >" +
                              out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.out = slurp(out);
  run.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return run;
}

class BaselineInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(scratch_directory("baseline_input"));
    const CliRun run =
        run_hinfmc("run " + source("nlpv.toml") + " --out " + campaign() + " --quiet");
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string source(const std::string& name) {
    return std::string(HINFMC_SOURCE_DIR) + "/tests/baselines/" + name;
  }
  static std::string campaign() { return (*dir_ / "run").string(); }
  /// The stored nlpv baseline changed by `change`, written as `name`; its path.
  static std::string changed(const std::string& name, const std::function<void(Json&)>& change) {
    Json json = Json::parse(slurp(source("nlpv.baseline.json")));
    change(json);
    const std::string path = (*dir_ / name).string();
    std::ofstream(path) << json.dump();
    return path;
  }
  /// regress against `baseline` (its standard input fed by `input`) exits 2 with one line on stderr
  /// holding every `named`.
  static void expect_refused(const std::string& baseline, const std::vector<std::string>& named,
                             const std::string& input = "") {
    const CliRun run = run_bounded("regress " + campaign() + " --baseline " + baseline, input);
    EXPECT_EQ(run.exit_code, 2) << baseline << ": " << run.out << run.err;
    EXPECT_EQ(count_lines(run.err), 1) << run.err;
    for (const std::string& text : named)
      EXPECT_NE(run.err.find(text), std::string::npos) << baseline << ": " << run.err;
    EXPECT_EQ(run.err.find("internal error"), std::string::npos) << run.err;
  }
  static fs::path* dir_;
};
fs::path* BaselineInput::dir_ = nullptr;

/// The key regress names a baseline row by (trial plant/scenario/measurement estimator xN).
std::string row_key(const Json& row) {
  return "trial " + row[0].dump() + " " + row[1].get<std::string>() + "/" +
         row[2].get<std::string>() + "/" + row[3].get<std::string>() + " " +
         row[5].get<std::string>() + " x" + row[6].dump();
}

TEST_F(BaselineInput, AFormatThatIsNotTheBaselineStringIsBadInputNamingFileAndFormat) {
  const std::string expected = "expected \"format\": \"hinfmc-baseline-2\"";
  const std::vector<std::pair<std::string, Json>> formats = {
      {"number.json", 2},
      {"null.json", nullptr},
      {"array.json", Json::array({"hinfmc-baseline-2"})},
      {"object.json", Json{{"version", 2}}},
      {"older.json", "hinfmc-baseline-1"}};
  for (const auto& [name, format] : formats) {
    const std::string path = changed(name, [&](Json& j) { j["format"] = format; });
    expect_refused(path, {path + ": not an hinfmc baseline", expected});
  }
  std::ofstream((*dir_ / "top_array.json").string()) << "[1, 2]";
  std::ofstream((*dir_ / "top_number.json").string()) << "2";
  for (const char* name : {"top_array.json", "top_number.json"})
    expect_refused((*dir_ / name).string(), {(*dir_ / name).string(), expected});
  // The unchanged baseline still matches (the refusals are of the file, not the campaign).
  EXPECT_EQ(
      run_hinfmc("regress " + campaign() + " --baseline " + source("nlpv.baseline.json")).exit_code,
      0);
}

TEST_F(BaselineInput, ADuplicatedRowOrSummaryCellIsAMalformedBaselineNamingIt) {
  const Json stored = Json::parse(slurp(source("nlpv.baseline.json")));
  ASSERT_GT(stored["rows"].size(), 8u);
  // A row appended twice (the others all present: before, it matched), a row copied over
  // another (before: one row "not in the baseline"), and the same for the last row.
  const std::string appended =
      changed("appended.json", [](Json& j) { j["rows"].push_back(j["rows"][5]); });
  expect_refused(appended, {appended + ": malformed baseline", "row " + row_key(stored["rows"][5]),
                            "appears twice"});
  const std::string copied = changed("copied.json", [](Json& j) { j["rows"][6] = j["rows"][5]; });
  expect_refused(copied, {copied, "row " + row_key(stored["rows"][5]), "appears twice"});
  const std::size_t last = stored["rows"].size() - 1;
  const std::string first_last =
      changed("first_last.json", [&](Json& j) { j["rows"][0] = j["rows"][last]; });
  expect_refused(first_last, {first_last, "row " + row_key(stored["rows"][last]), "appears twice"});
  // A duplicated summary group and paired comparison.
  const Json& group = stored["summary"]["groups"][3];
  const std::string groups = changed(
      "groups.json", [](Json& j) { j["summary"]["groups"].push_back(j["summary"]["groups"][3]); });
  expect_refused(groups, {groups,
                          "summary " + group["plant"].get<std::string>() + "/" +
                              group["scenario"].get<std::string>(),
                          group["metric"].get<std::string>() + " appears twice"});
  ASSERT_FALSE(stored["summary"]["paired"].empty());
  const std::string paired = changed(
      "paired.json", [](Json& j) { j["summary"]["paired"].push_back(j["summary"]["paired"][0]); });
  expect_refused(paired, {paired, "paired ", "appears twice"});
}

TEST_F(BaselineInput, ABaselineOverTheLimitIsRefusedBeforeOrWhileReadingIt) {
  const std::string limit = "256 MiB";
  // Endless devices and pipes are read up to the limit, not until memory runs out.
  expect_refused("/dev/zero", {"/dev/zero: larger than " + limit, "limit of a baseline file"});
  expect_refused("/dev/stdin < /dev/zero", {"/dev/stdin: larger than " + limit});
  expect_refused("/dev/stdin", {"/dev/stdin: larger than " + limit}, "yes");
  // A regular file is sized first: one byte over the limit (sparse, so it costs no disk).
  const fs::path big = *dir_ / "big.json";
  std::ofstream(big.string()) << "{";
  fs::resize_file(big, (std::uintmax_t{256} << 20) + 1);
  expect_refused(big.string(), {big.string() + ": larger than " + limit});
  // Within the limit, a baseline through a pipe is read as from a file.
  const CliRun piped = run_bounded("regress " + campaign() + " --baseline /dev/stdin < " +
                                   source("nlpv.baseline.json"));
  EXPECT_EQ(piped.exit_code, 0) << piped.out << piped.err;
}

/// The campaign row's finished_at of the database in `dir` set to `value` (NULL when empty).
void set_finished_at(const std::string& dir, const std::string& value) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/results.sqlite").c_str(), &db), SQLITE_OK);
  const std::string sql = "UPDATE campaign SET finished_at = " +
                          (value.empty() ? std::string("NULL") : "'" + value + "'");
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
  reseal(dir + "/results.sqlite");
}

class UnfinishedCampaign : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_directory("unfinished"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string campaign(long long trials) const {
    const std::string file = path("c" + std::to_string(trials) + ".toml");
    std::ofstream(file) << "[campaign]\nseed = 5\ntrials = " << trials
                        << "\nblock_size = 4\nplants = [\"nlpv\"]\n";
    return file;
  }
  /// export and --write-baseline of `dir` both exit 2, naming it as unfinished, and write
  /// nothing.
  void expect_refused(const std::string& dir) const {
    for (const std::string& arguments :
         {"export " + dir + " --csv " + path("x.csv"),
          "regress " + dir + " --write-baseline " + path("b.json")}) {
      const CliRun run = run_hinfmc(arguments);
      EXPECT_EQ(run.exit_code, 2) << arguments << ": " << run.out << run.err;
      EXPECT_EQ(count_lines(run.err), 1) << run.err;
      EXPECT_NE(run.err.find(dir + ": unfinished campaign"), std::string::npos) << run.err;
      EXPECT_NE(run.err.find("run --resume first"), std::string::npos) << run.err;
    }
    EXPECT_FALSE(fs::exists(path("x.csv")));
    EXPECT_FALSE(fs::exists(path("b.json")));
  }
  /// export and --write-baseline of `dir` both succeed with at least one row.
  void expect_accepted(const std::string& dir) const {
    const CliRun exported = run_hinfmc("export " + dir + " --csv " + path("ok.csv"));
    EXPECT_EQ(exported.exit_code, 0) << dir << ": " << exported.err;
    EXPECT_GT(count_lines(slurp(path("ok.csv"))), 1);
    const CliRun recorded = run_hinfmc("regress " + dir + " --write-baseline " + path("ok.json"));
    EXPECT_EQ(recorded.exit_code, 0) << dir << ": " << recorded.err;
    EXPECT_FALSE(Json::parse(slurp(path("ok.json")))["rows"].empty());
    fs::remove(path("ok.csv"));
    fs::remove(path("ok.json"));
  }
  fs::path dir_;
};

TEST_F(UnfinishedCampaign, ARunningStoppedOrKilledCampaignIsRefusedAFinishedShardIsNot) {
  // While it runs (it would take hours), then once stopped by SIGINT.
  const std::string live = path("live");
  const std::string script =
      "sh -c '" + std::string(HINFMC_EXECUTABLE) + " run " + campaign(1000000) + " --out " + live +
      " --threads 1 --quiet 2>/dev/null & pid=$!; while [ ! -s " + live +
      "/results.sqlite ]; do sleep 0.02; done; sleep 0.5; " + HINFMC_EXECUTABLE + " export " +
      live + " --csv " + path("x.csv") + " 2>" + path("running_export.err") + "; echo $? > " +
      path("running_export.code") + "; " + HINFMC_EXECUTABLE + " regress " + live +
      " --write-baseline " + path("b.json") + " 2>" + path("running_baseline.err") +
      "; echo $? > " + path("running_baseline.code") + "; kill -INT $pid; wait $pid; echo $? > " +
      path("live.code") + "'";
  ASSERT_EQ(std::system(script.c_str()), 0);
  for (const char* name : {"running_export", "running_baseline"}) {
    EXPECT_EQ(slurp(path(std::string(name) + ".code")), "2\n") << name;
    const std::string err = slurp(path(std::string(name) + ".err"));
    EXPECT_NE(err.find(live + ": unfinished campaign"), std::string::npos) << err;
    EXPECT_EQ(count_lines(err), 1) << err;
  }
  EXPECT_EQ(slurp(path("live.code")), "130\n");
  expect_refused(live);

  // A shard killed by SIGKILL mid-run.
  const std::string killed = path("killed");
  const std::string kill_script =
      "sh -c '" + std::string(HINFMC_EXECUTABLE) + " run " + campaign(1000000) + " --out " +
      killed + " --shard 0/2 --threads 1 --quiet 2>/dev/null & pid=$!; while [ ! -s " + killed +
      "/results.sqlite ]; do sleep 0.02; done; sleep 0.5; " +
      "kill -KILL $pid; wait $pid 2>/dev/null; true'";
  ASSERT_EQ(std::system(kill_script.c_str()), 0);
  expect_refused(killed);

  // Finished: a whole campaign and a shard (shards record finished_at as a campaign does).
  const std::string whole = path("whole"), shard = path("shard");
  ASSERT_EQ(run_hinfmc("run " + campaign(8) + " --out " + whole + " --quiet").exit_code, 0);
  ASSERT_EQ(run_hinfmc("run " + campaign(8) + " --out " + shard + " --shard 1/2 --quiet").exit_code,
            0);
  expect_accepted(whole);
  expect_accepted(shard);
  // A database whose finished_at is empty is refused; --resume, as the message says, finishes
  // it (nothing is left to run) and it exports again.
  for (const std::string& dir : {whole, shard}) {
    set_finished_at(dir, "");
    expect_refused(dir);
    const std::string resume = "run " + campaign(8) + " --out " + dir +
                               (dir == shard ? " --shard 1/2" : "") + " --resume --quiet";
    ASSERT_EQ(run_hinfmc(resume).exit_code, 0) << resume;
    expect_accepted(dir);
  }
}

}  // namespace
}  // namespace hinfmc::testing
