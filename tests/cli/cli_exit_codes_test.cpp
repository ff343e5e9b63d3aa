// The exit codes and messages docs/cli.md promises, one row per defect class of the hostile
// audit (command execution, outputs over inputs, edited databases, signals, codes and
// messages, memory settings, the small print, directory ownership): each command exits with
// its code and one line on stderr that names what it is about. The classes' own suites test
// many instances each; this table keeps the promise in one place.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/cli_runner.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

struct Expected {
  const char* what;
  std::string command;  ///< {dir} stands for the suite's directory
  int exit_code;
  std::string names;  ///< a fragment of the one line on stderr
};

class ExitCodes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(scratch_directory("exit_codes_suite"));
    write("c.toml", "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n");
    ASSERT_EQ(run_hinfmc("run " + at("c.toml") + " --out " + at("c") + " --quiet").exit_code, 0);
    fs::create_directories(*dir_ / "edited");
    fs::copy_file(*dir_ / "c" / "results.sqlite", *dir_ / "edited" / "results.sqlite");
    ASSERT_EQ(std::system(("sqlite3 " + at("edited/results.sqlite") +
                           " \"UPDATE metrics SET rmse = rmse * 2 WHERE trial = 1\"")
                              .c_str()),
              0);
    write("hostile.toml", "[campaign]\nname = \"a\\nsystem 'touch x'\"\n");
    write("noise0.toml",
          "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\nscenarios = [\"s\"]\n"
          "estimators = [\"ekf\"]\n[scenario.s]\nbase = \"paper-1\"\nmeasurement_noise = 0\n");
    write("infeasible.toml", "[synthesis]\nL_f = 1e4\n");
    write("block0.toml", "[campaign]\nblock_size = 0\n");
    write("format2.json", "{\"format\": 2}\n");
    // A configuration named as the figure `trial` writes beside it.
    fs::create_directories(*dir_ / "t");
    fs::copy_file(*dir_ / "c.toml", *dir_ / "t" / "trial.svg");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static void write(const std::string& name, const std::string& text) {
    std::ofstream(*dir_ / name, std::ios::binary) << text;
  }
  static std::string at(const std::string& name) { return (*dir_ / name).string(); }
  static fs::path* dir_;
};

fs::path* ExitCodes::dir_ = nullptr;

TEST_F(ExitCodes, EveryClassExitsWithItsCodeAndOneLineNamingIt) {
  const std::string exe = HINFMC_EXECUTABLE;
  const std::vector<Expected> table = {
      // 1. a name that would be a gnuplot command: refused where it is read
      {"hostile name", "run {dir}/hostile.toml --out {dir}/h --quiet", 2, "[campaign] name"},
      // 2. an output that is an input
      {"output over input", "trial --config {dir}/t/trial.svg --out {dir}/t", 2, "--out"},
      {"output over the database", "export {dir}/c --csv {dir}/c/results.sqlite", 2,
       "which this command reads"},
      // 3. an edited database
      {"edited database", "export {dir}/edited --csv {dir}/e.csv", 2,
       "a damaged or edited database"},
      // 5. codes and messages
      {"noise a filter divides by", "run {dir}/noise0.toml --out {dir}/n --quiet", 2,
       "measurement_noise"},
      {"no certified gains", "synth --config {dir}/infeasible.toml --json {dir}/s.json", 3,
       "[synthesis] bounded-real"},
      {"baseline of another format", "regress {dir}/c --baseline {dir}/format2.json", 2, "format"},
      {"a full device", "export {dir}/c --csv /dev/full", 1, "cannot write"},
      // 6. a memory setting out of range
      {"block size", "run {dir}/block0.toml --out {dir}/b --quiet", 2, "block_size"},
      // 7. a flag that would be ignored
      {"ignored flag", "worst-case --versus ekf --evaluations 20 --out {dir}/w", 2, "--versus"},
      // 8. an output inside another's directory
      {"inside a campaign", "run {dir}/c.toml --out {dir}/c/fig/mine --quiet", 2,
       "lies inside the campaign"},
  };
  for (const Expected& row : table) {
    std::string command = row.command;
    for (std::size_t at = command.find("{dir}"); at != std::string::npos;
         at = command.find("{dir}"))
      command.replace(at, 5, dir_->string());
    const CliRun run = run_hinfmc(command);
    EXPECT_EQ(run.exit_code, row.exit_code) << row.what << ": " << command << "\n" << run.err;
    EXPECT_EQ(count_lines(run.err), 1) << row.what << "\n" << run.err;
    EXPECT_NE(run.err.find(row.names), std::string::npos) << row.what << "\n" << run.err;
    EXPECT_FALSE(fs::exists("x")) << "a command ran";
  }
  // Standard output that cannot be written, help included: run_hinfmc redirects stdout
  // itself, so the shell is called directly.
  const std::string err = at("full.err");
  for (const std::string& flags : {std::string("--help"), "synth --json " + at("s2.json")}) {
    const int status = std::system((exe + " " + flags + " > /dev/full 2> " + err).c_str());
    EXPECT_EQ(WEXITSTATUS(status), 1) << flags << ": " << slurp(err);
    EXPECT_NE(slurp(err).find("cannot write to standard output"), std::string::npos) << flags;
  }
  // 4. a signal: covered with its timing by cli.signal_stops_a_large_sweep and by
  // CampaignCli.ASignalMidBlockStopsWithinATrial… (exit 130, the resume command printed).
}

}  // namespace
}  // namespace hinfmc::testing
