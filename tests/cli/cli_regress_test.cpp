// hinfmc regress against the stored baselines in tests/baselines/, and its drift detection.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"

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

}  // namespace
}  // namespace hinfmc::testing
