// Flag combinations in which one flag would be silently ignored: refused with exit 2 and one
// line naming both flags, before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/cli_runner.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

class WorstCaseFlags : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_directory("flags"); }
  void TearDown() override { fs::remove_all(dir_); }
  /// worst-case on the nlpv paper-1 case with a small budget, writing into DIR/name.
  std::string worst_case(const std::string& flags, const std::string& name = "out") const {
    return "worst-case --plant nlpv --scenario paper-1 --evaluations 20 --out " +
           (dir_ / name).string() + " " + flags;
  }
  /// `flags` exits 2 with one line holding every `named`, and creates no --out.
  void expect_refused(const std::string& flags, const std::vector<std::string>& named) const {
    const CliRun run = run_hinfmc(worst_case(flags));
    EXPECT_EQ(run.exit_code, 2) << flags << ": " << run.out << run.err;
    EXPECT_EQ(count_lines(run.err), 1) << flags << ": " << run.err;
    for (const std::string& text : named)
      EXPECT_NE(run.err.find(text), std::string::npos) << flags << ": " << run.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << flags;
  }
  fs::path dir_;
};

TEST_F(WorstCaseFlags, VersusIsRefusedUnlessTheObjectiveIsTheRatio) {
  expect_refused("--versus ekf", {"--versus ekf", "--objective steady-rmse", "--objective ratio"});
  expect_refused("--objective steady-rmse --versus ukf",
                 {"--versus ukf", "--objective steady-rmse", "--objective ratio"});
  expect_refused("--objective l2-gain --versus ekf",
                 {"--versus ekf", "--objective l2-gain", "--objective ratio"});
  // The ratio itself takes --versus and runs.
  const CliRun ratio = run_hinfmc(worst_case("--objective ratio --versus ekf", "ratio"));
  EXPECT_EQ(ratio.exit_code, 0) << ratio.err;
  EXPECT_TRUE(fs::exists(dir_ / "ratio" / "worst_case.json"));
}

TEST_F(WorstCaseFlags, StartsIsRefusedWithoutACampaign) {
  for (const char* starts : {"3", "0", "7"})
    expect_refused(std::string("--starts ") + starts,
                   {std::string("--starts ") + starts, "without --campaign"});
  expect_refused("--objective ratio --versus ekf --starts 2", {"--starts 2", "--campaign"});
  // Without --starts, no campaign is needed.
  const CliRun plain = run_hinfmc(worst_case("", "plain"));
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
}

TEST_F(WorstCaseFlags, StateAndInitialErrorAreRefusedForTheL2Gain) {
  for (const char* state : {"x1", "x4", "all"})
    expect_refused(std::string("--objective l2-gain --state ") + state,
                   {std::string("--state ") + state, "--objective l2-gain"});
  // The gain is measured from x̂₀ = x₀: an initial error would be overwritten.
  expect_refused("--objective l2-gain --initial-error 0.1",
                 {"--initial-error 0.1", "--objective l2-gain"});
  // The same flags apply to the other objectives and run.
  const CliRun state = run_hinfmc(worst_case("--state x1 --initial-error 0.1", "state"));
  EXPECT_EQ(state.exit_code, 0) << state.err;
  const CliRun gain = run_hinfmc(worst_case("--objective l2-gain", "gain"));
  EXPECT_EQ(gain.exit_code, 0) << gain.err;
}

}  // namespace
}  // namespace hinfmc::testing
