// Directory ownership (base/output.hpp, require_own_output_directory): no command writes its
// output inside a directory another output owns — a campaign's (its fig/ too), a
// reproduction's (its campaigns too), a worst-case search's, a trial's — nor into a directory
// that holds one below it. Every such --out is refused with exit 2, one line naming it, and
// nothing is created or changed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "tests/support/cli_runner.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

/// Every path below `dir`, relative to it.
std::set<std::string> tree(const fs::path& dir) {
  std::set<std::string> paths;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    paths.insert(fs::relative(entry.path(), dir).string());
  return paths;
}

class DirectoryOwnership : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(scratch_directory("ownership_suite"));
    std::ofstream(*root_ / "c.toml") << "[campaign]\ntrials = 2\nplants = [\"nlpv\"]\n"
                                        "scenarios = [\"paper-1\"]\n";
    ASSERT_EQ(run_hinfmc("run " + config() + " --out " + at("campaign") + " --quiet").exit_code, 0);
    ASSERT_EQ(run_hinfmc("trial --config " + config() + " --out " + at("trial")).exit_code, 0);
    ASSERT_EQ(
        run_hinfmc("worst-case " + config() + " --evaluations 20 --out " + at("worst")).exit_code,
        0);
    // A reproduction's layout (its two campaigns) without running one: ownership is told by
    // the files a directory holds.
    for (const char* part : {"paper-faithful", "rigorous"}) {
      fs::create_directories(*root_ / "reproduction" / part);
      fs::copy_file(*root_ / "campaign" / "results.sqlite",
                    *root_ / "reproduction" / part / "results.sqlite");
    }
    // A directory that holds a campaign two levels down.
    fs::create_directories(*root_ / "holder" / "deep");
    fs::copy(*root_ / "campaign", *root_ / "holder" / "deep" / "c", fs::copy_options::recursive);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static std::string config() { return (*root_ / "c.toml").string(); }
  static std::string at(const std::string& name) { return (*root_ / name).string(); }
  static fs::path* root_;
};

fs::path* DirectoryOwnership::root_ = nullptr;

TEST_F(DirectoryOwnership, NoCommandWritesInsideOrAroundAnotherOutput) {
  const std::vector<std::pair<std::string, std::string>> placements = {
      {"campaign/sub", "lies inside the campaign"},
      {"campaign/fig/sub", "lies inside the campaign"},
      {"reproduction/sub", "lies inside the reproduction"},
      {"reproduction/paper-faithful/sub", "lies inside the campaign"},
      {"worst/sub", "lies inside the worst-case search"},
      {"worst/fig/x", "lies inside the worst-case search"},
      {"trial/sub", "lies inside the trial"},
      {"holder", "holds the campaign in"}};
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"run", "run " + config() + " --out {} --quiet"},
      {"merge", "merge --out {} " + at("campaign")},
      {"worst-case", "worst-case " + config() + " --evaluations 20 --out {}"},
      {"trial", "trial --config " + config() + " --out {}"},
      {"reproduce", "reproduce --out {} --trials 2"}};
  const std::set<std::string> before = tree(*root_);
  for (const auto& [placement, named] : placements)
    for (const auto& [name, pattern] : commands) {
      std::string command = pattern;
      command.replace(command.find("{}"), 2, at(placement));
      const CliRun run = run_hinfmc(command);
      EXPECT_EQ(run.exit_code, 2) << command << "\n" << run.err;
      EXPECT_EQ(count_lines(run.err), 1) << command << "\n" << run.err;
      EXPECT_NE(run.err.find("--out " + at(placement) + ": " + named), std::string::npos)
          << command << "\n"
          << run.err;
      EXPECT_EQ(tree(*root_), before) << command;
    }
}

TEST_F(DirectoryOwnership, AnOutputsOwnPartsAndSiblingsAreNotAnothers) {
  // A reproduction holds its two campaigns; a campaign directory holds its own fig/; siblings
  // under one results/ folder own nothing of each other.
  EXPECT_NO_THROW(study::require_own_output_directory(at("reproduction"), "--out",
                                                      study::OwnedOutput::Reproduction));
  EXPECT_THROW(study::require_own_output_directory(at("reproduction"), "--out",
                                                   study::OwnedOutput::Campaign),
               study::InputError);
  EXPECT_NO_THROW(
      study::require_own_output_directory(at("campaign"), "--out", study::OwnedOutput::Campaign));
  EXPECT_NO_THROW(
      study::require_own_output_directory(at("new-sibling"), "--out", study::OwnedOutput::Trial));
  // A symlink below the directory is not followed: a link to a campaign is no campaign here.
  fs::create_directories(*root_ / "linker");
  fs::create_directory_symlink(*root_ / "campaign", *root_ / "linker" / "link");
  EXPECT_NO_THROW(
      study::require_own_output_directory(at("linker"), "--out", study::OwnedOutput::Campaign));
  fs::remove_all(*root_ / "linker");
}

}  // namespace
}  // namespace hinfmc::testing
