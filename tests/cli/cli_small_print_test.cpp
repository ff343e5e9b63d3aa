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
