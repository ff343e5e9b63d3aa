// Storage faults mid-run: a full disk (a small tmpfs) and an output directory made
// read-only while a campaign writes (chattr +i, which binds root too: no new journal file
// can be created). Each must fail cleanly (exit 1, one line) with the finished trials
// intact: the committed rows equal those of an undisturbed run of the same trials. Where
// the sandbox does not permit mount or chattr, the test is skipped.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/cli_runner.hpp"
#include "tests/support/reseal.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

class StorageFault : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_directory("fault");
    fs::create_directories(dir_ / "mnt");
  }
  void TearDown() override {
    if (mounted_) ::umount2((dir_ / "mnt").c_str(), MNT_DETACH);
    fs::remove_all(dir_);
  }
  bool mount_tmpfs(const std::string& size) {
    const std::string options = "size=" + size;
    mounted_ = ::mount("tmpfs", (dir_ / "mnt").c_str(), "tmpfs", 0, options.c_str()) == 0;
    return mounted_;
  }
  std::string campaign(long long trials) const {
    const std::string path = (dir_ / ("c" + std::to_string(trials) + ".toml")).string();
    std::ofstream(path) << "[campaign]\nseed = 8\ntrials = " << trials
                        << "\nblock_size = 4\nplants = [\"nlpv\"]\n";
    return path;
  }
  /// Export rows of `out` and the number of trials they hold.
  std::pair<std::string, long long> exported(const std::string& out) const {
    const std::string csv = (dir_ / "export.csv").string();
    const CliRun run = run_hinfmc("export " + out + " --csv " + csv);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    const std::string text = slurp(csv);
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    long long last = -1;
    while (std::getline(in, line)) last = std::stoll(line.substr(0, line.find(',')));
    return {text, last + 1};
  }
  void expect_prefix_of_undisturbed_run(const std::string& out) {
    // export refuses an unfinished campaign, which a failed run is: a copy of its database,
    // marked finished, gives its committed rows (the original stays as the fault left it).
    const fs::path copy = dir_ / "committed";
    fs::remove_all(copy);
    fs::create_directories(copy);
    for (const char* file : {"results.sqlite", "results.sqlite-wal"})  // committed, uncheckpointed
      if (fs::exists(fs::path(out) / file)) fs::copy_file(fs::path(out) / file, copy / file);
    // A finished campaign holds all its trials (store/integrity.hpp): the copy becomes one of
    // the committed trials, which are a prefix of the trial indices.
    const std::string mark = "sqlite3 " + (copy / "results.sqlite").string() +
                             " \"UPDATE campaign SET finished_at = 'marked by the test', trials = "
                             "(SELECT MAX(trial) + 1 FROM trials), end_trial = (SELECT MAX(trial) "
                             "+ 1 FROM trials)\"";
    ASSERT_EQ(std::system(mark.c_str()), 0) << mark;
    reseal((copy / "results.sqlite").string());
    const auto [rows, trials] = exported(copy.string());
    ASSERT_GT(trials, 0) << "no trial was committed before the fault";
    const std::string reference = (dir_ / "reference").string();
    ASSERT_EQ(run_hinfmc("run " + campaign(trials) + " --out " + reference + " --quiet").exit_code,
              0);
    EXPECT_EQ(rows, exported(reference).first);
  }
  fs::path dir_;
  bool mounted_ = false;
};

TEST_F(StorageFault, FullDiskMidRunFailsCleanlyWithFinishedTrialsIntact) {
  // 1 MB holds the campaign row, the design and the first block (with trial 0's series);
  // the following blocks fill it within a few hundred trials.
  if (!mount_tmpfs("1m")) GTEST_SKIP() << "cannot mount a tmpfs here";
  const std::string out = (dir_ / "mnt" / "run").string();
  const CliRun run = run_hinfmc("run " + campaign(5000) + " --out " + out + " --quiet");
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_EQ(count_lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("cannot commit trials"), std::string::npos) << run.err;
  expect_prefix_of_undisturbed_run(out);
}

// A full disk while the report is written (the campaign copied onto a tmpfs with 256 kB to
// spare) is a storage failure, exit 1 naming what could not be written, never "internal
// error"; the campaign is intact, and its report is written once there is room.
TEST_F(StorageFault, AFullDiskWhileTheReportIsWrittenIsAStorageFailure) {
  const fs::path ran = dir_ / "c";
  ASSERT_EQ(run_hinfmc("run " + campaign(4) + " --out " + ran.string() + " --quiet").exit_code, 0);
  const auto database = fs::file_size(ran / "results.sqlite");
  if (!mount_tmpfs(std::to_string((database + (256 << 10)) / 1024 + 1) + "k"))
    GTEST_SKIP() << "cannot mount a tmpfs here";
  const fs::path out = dir_ / "mnt" / "c";
  fs::create_directories(out);
  fs::copy_file(ran / "results.sqlite", out / "results.sqlite");
  const CliRun report = run_hinfmc("report " + out.string());
  EXPECT_EQ(report.exit_code, 1) << report.err;
  EXPECT_EQ(count_lines(report.err), 1) << report.err;
  EXPECT_EQ(report.err.find("internal error"), std::string::npos) << report.err;
  EXPECT_NE(report.err.find("cannot write"), std::string::npos) << report.err;
  EXPECT_FALSE(fs::exists(out / "report.html"));
  EXPECT_EQ(run_hinfmc("export " + out.string() + " --csv " + (dir_ / "x.csv").string()).exit_code,
            0);
  EXPECT_EQ(run_hinfmc("report " + ran.string()).exit_code, 0);
}

TEST_F(StorageFault, OutputDirectoryMadeReadOnlyMidRunFailsCleanlyWithFinishedTrialsIntact) {
  const fs::path out = dir_ / "run";
  fs::create_directories(out);
  if (std::system(
          ("chattr +i " + out.string() + " 2>/dev/null && chattr -i " + out.string()).c_str()) != 0)
    GTEST_SKIP() << "chattr is not permitted here";
  const std::string err = (dir_ / "err.txt").string();
  fs::remove(out);
  const std::string script = "sh -c '" + std::string(HINFMC_EXECUTABLE) + " run " + campaign(5000) +
                             " --out " + out.string() + " --quiet 2>" + err +
                             " & pid=$!; while [ ! -s " + (out / "results.sqlite").string() +
                             " ]; do sleep 0.05; done; sleep 0.4; chattr +i " + out.string() +
                             "; wait $pid; echo $? > " + (dir_ / "code").string() + "; chattr -i " +
                             out.string() + "'";
  ASSERT_EQ(std::system(script.c_str()), 0);
  EXPECT_EQ(slurp((dir_ / "code").string()), "1\n") << slurp(err);
  EXPECT_EQ(count_lines(slurp(err)), 1) << slurp(err);
  EXPECT_NE(slurp(err).find("cannot commit trials"), std::string::npos) << slurp(err);
  expect_prefix_of_undisturbed_run(out.string());
}

}  // namespace
}  // namespace hinfmc::testing
