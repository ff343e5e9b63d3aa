// The small print of the command line: the resume command an interrupted run prints can be
// pasted into a shell as it is, whatever its paths hold (spaces, quotes); help and version
// that cannot be written (a full disk) are a failure, not exit 0.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "hinfmc/base/output.hpp"
#include "tests/support/cli_runner.hpp"

extern char** environ;

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

TEST(SmallPrint, ShellWordsPasteBackAsTheSameArgument) {
  for (const std::string& word :
       {std::string("plain/path-1.toml"), std::string("a b"), std::string("it's"),
        std::string("$(touch x)"), std::string("`x`;|&<>*?~#!\"\\"), std::string("")}) {
    const std::string quoted = study::shell_word(word);
    const std::string out = temporary_file();
    ASSERT_EQ(std::system(("printf %s " + quoted + " > " + out).c_str()), 0) << quoted;
    EXPECT_EQ(slurp(out), word) << quoted;
    std::remove(out.c_str());
  }
  EXPECT_EQ(study::shell_word("results/c1"), "results/c1");  // left readable when it can be
}

TEST(SmallPrint, TheResumeCommandOfAnInterruptedRunPastesAsItIs) {
  const fs::path dir = scratch_directory("small_print");
  const fs::path awkward = dir / "it's a dir";
  fs::create_directories(awkward);
  const std::string campaign = (awkward / "one block.toml").string();
  std::ofstream(campaign) << "[campaign]\nseed = 9\ntrials = 3000\nblock_size = 3000\n"
                             "plants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n"
                             "estimators = [\"hinf\", \"ekf\"]\n";
  const std::string out = (awkward / "out $x").string();
  const std::string log = (dir / "run.log").string();
  // Started without a shell, so the paths reach hinfmc as they are; stopped by SIGINT once
  // trials are being stored.
  std::vector<std::string> args = {HINFMC_EXECUTABLE, "run", campaign, "--out", out,
                                   "--threads",       "1",   "--quiet"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  const fs::path database = fs::path(out) / "results.sqlite";
  for (int i = 0; i < 6000 && !(fs::exists(database) && fs::file_size(database) > 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 130) << slurp(log);
  const std::string message = slurp(log);
  const std::string lead = "continue with: hinfmc ";
  const std::size_t at = message.find(lead);
  ASSERT_NE(at, std::string::npos) << message;
  std::string resume = message.substr(at + lead.size());
  resume = resume.substr(0, resume.find('\n'));
  // Pasted into a shell as printed (with this build's executable for `hinfmc`).
  const int resumed = std::system((std::string(HINFMC_EXECUTABLE) + " " + resume).c_str());
  ASSERT_TRUE(WIFEXITED(resumed) && WEXITSTATUS(resumed) == 0) << resume;
  const CliRun exported =
      run_hinfmc("export " + study::shell_word(out) + " --csv " + (dir / "rows.csv").string());
  EXPECT_EQ(exported.exit_code, 0) << exported.err;
  // The header, then every trial of the one case: two estimators, four states each.
  EXPECT_EQ(count_lines(slurp((dir / "rows.csv").string())), 1 + 3000 * 2 * 4);
  fs::remove_all(dir);
}

TEST(SmallPrint, AnExportToAFullDeviceIsAStorageFailure) {
  const fs::path dir = scratch_directory("small_print_full");
  const std::string campaign = (dir / "c.toml").string();
  std::ofstream(campaign) << "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\n"
                             "scenarios = [\"paper-1\"]\n";
  ASSERT_EQ(run_hinfmc("run " + campaign + " --out " + (dir / "c").string() + " --quiet").exit_code,
            0);
  const CliRun full = run_hinfmc("export " + (dir / "c").string() + " --csv /dev/full");
  EXPECT_EQ(full.exit_code, 1) << full.err;
  EXPECT_EQ(count_lines(full.err), 1) << full.err;
  EXPECT_NE(full.err.find("--csv /dev/full: cannot write"), std::string::npos) << full.err;
  fs::remove_all(dir);
}

// Under mpirun, run and reproduce are parallel and every other command runs on rank 0 alone:
// a two-rank reproduce and merge each finish with their reports (the second rank once met
// the first one's directory lock, exit 2, and merge left no report).
TEST(SmallPrint, ReproduceAndMergeUnderMpirunFinishWithTheirReports) {
  if (!HINFMC_TESTS_WITH_MPI || std::system("command -v mpirun >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "built without MPI";
  const fs::path dir = scratch_directory("small_print_mpi");
  const std::string mpirun = "mpirun --allow-run-as-root --oversubscribe -n 2 ";
  const std::string exe = HINFMC_EXECUTABLE;
  const std::string log = (dir / "mpi.log").string();
  const auto run = [&](const std::string& arguments) {
    const int status =
        std::system((mpirun + exe + " " + arguments + " > " + log + " 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(run("reproduce --out " + (dir / "r").string() + " --trials 2 --threads 1"), 0)
      << slurp(log);
  EXPECT_TRUE(fs::exists(dir / "r" / "reproduction.html")) << slurp(log);
  EXPECT_TRUE(fs::exists(dir / "r" / "rigorous" / "report.html")) << slurp(log);
  const std::string campaign = (dir / "c.toml").string();
  std::ofstream(campaign) << "[campaign]\ntrials = 4\nplants = [\"nlpv\"]\n"
                             "scenarios = [\"paper-1\"]\n";
  for (const char* shard : {"0/2", "1/2"}) {
    const std::string out = (dir / ("s" + std::string(1, shard[0]))).string();
    ASSERT_EQ(run_hinfmc("run " + campaign + " --out " + out + " --shard " + shard + " --quiet")
                  .exit_code,
              0);
  }
  EXPECT_EQ(run("merge --out " + (dir / "m").string() + " " + (dir / "s0").string() + " " +
                (dir / "s1").string()),
            0)
      << slurp(log);
  EXPECT_TRUE(fs::exists(dir / "m" / "report.html")) << slurp(log);
  EXPECT_EQ(
      run_hinfmc("export " + (dir / "m").string() + " --csv " + (dir / "m.csv").string()).exit_code,
      0);
  fs::remove_all(dir);
}

TEST(SmallPrint, HelpAndVersionThatCannotBeWrittenFail) {
  const std::string err = temporary_file();
  for (const char* flags : {"--help", "--version", "run --help"}) {
    const int status = std::system(
        (std::string(HINFMC_EXECUTABLE) + " " + flags + " > /dev/full 2> " + err).c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1) << flags << ": " << slurp(err);
    EXPECT_NE(slurp(err).find("cannot write to standard output"), std::string::npos) << slurp(err);
  }
  std::remove(err.c_str());
}

}  // namespace
}  // namespace hinfmc::testing
