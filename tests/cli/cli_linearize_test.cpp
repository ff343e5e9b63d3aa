// hinfmc linearize and the CLI contract, through the real executable.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hinfmc/sim/arm.hpp"
#include "tests/support/cli_runner.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

class LinearizeCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_directory("cli"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(LinearizeCli, WritesArmParametersAndDefaultVertexPoints) {
  const CliRun run = run_hinfmc("linearize --json " + path("lin.json"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(slurp(path("lin.json")));
  for (const char* key :
       {"link_mass", "link_length", "com", "inertia_about_com", "friction", "payload", "gravity"})
    EXPECT_TRUE(j["arm"].contains(key)) << key;
  EXPECT_EQ(j["arm"]["payload"].get<double>(), 0.5);
  ASSERT_EQ(j["points"].size(), 2u);
  // The JSON carries exactly what the library computes (full precision round trip).
  sim::Arm arm;
  for (int p = 0; p < 2; ++p) {
    const auto& point = j["points"][p];
    const Eigen::Vector2d q(point["q"][0].get<double>(), point["q"][1].get<double>());
    const sim::Linearization lin = arm.linearize(q);
    ASSERT_EQ(point["A"].size(), 4u);
    ASSERT_EQ(point["B"].size(), 4u);
    for (int r = 0; r < 4; ++r) {
      ASSERT_EQ(point["A"][r].size(), 4u);
      ASSERT_EQ(point["B"][r].size(), 2u);
      for (int c = 0; c < 4; ++c) EXPECT_EQ(point["A"][r][c].get<double>(), lin.A(r, c));
      for (int c = 0; c < 2; ++c) EXPECT_EQ(point["B"][r][c].get<double>(), lin.B(r, c));
    }
    EXPECT_EQ(point["tau"][0].get<double>(), lin.tau[0]);
  }
}

TEST_F(LinearizeCli, PayloadAndPointsFromTheCommandLine) {
  const CliRun run = run_hinfmc(
      "linearize --payload 2 --at 1.5707963267948966,0 --at 0.1,0.2 "
      "--json " +
      path("lin.json"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(slurp(path("lin.json")));
  EXPECT_EQ(j["arm"]["payload"].get<double>(), 2.0);
  ASSERT_EQ(j["points"].size(), 2u);
  // Holding torque at the horizontal: g[(m1 c1 + (m2 + mp) l1) + m2 c2 + mp l2].
  const double expected = 9.81 * ((2.0 * 0.25 + 3.5 * 0.5) + 1.5 * 0.2 + 2.0 * 0.4);
  EXPECT_NEAR(j["points"][0]["tau"][0].get<double>(), expected, 1e-10);
}

TEST_F(LinearizeCli, ConfigFileIsRead) {
  {
    std::ofstream(path("arm.toml")) << "[arm]\npayload = 0\n[polytope]\n"
                                       "operating_points = [[0,0],[0.2,0.1],[0.4,0.2]]\n";
  }
  const CliRun run =
      run_hinfmc("linearize --config " + path("arm.toml") + " --json " + path("lin.json"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(slurp(path("lin.json")));
  EXPECT_EQ(j["arm"]["payload"].get<double>(), 0.0);
  EXPECT_EQ(j["points"].size(), 3u);
}

TEST_F(LinearizeCli, HelpAndVersionExitZero) {
  const CliRun help = run_hinfmc("linearize --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--payload"), std::string::npos);
  const CliRun version = run_hinfmc("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out.rfind("hinfmc ", 0), 0u) << version.out;
}

struct BadInput {
  const char* arguments;  // {dir} is replaced by the test's directory
  const char* named;      // what the one-line message must mention
};

class LinearizeBadInput : public LinearizeCli, public ::testing::WithParamInterface<BadInput> {};

TEST_P(LinearizeBadInput, ExitsTwoWithOneLineNamingTheInputAndKeepsExistingOutput) {
  {
    std::ofstream(path("bad.toml")) << "[arm\npayload = 1\n";
    std::ofstream(path("negative.toml")) << "[arm]\nlink_mass = [-2, 1]\n";
    std::ofstream(path("lin.json")) << "previous results\n";
  }
  std::string arguments = GetParam().arguments;
  for (std::size_t at; (at = arguments.find("{dir}")) != std::string::npos;)
    arguments.replace(at, 5, dir_.string());
  const CliRun run = run_hinfmc(arguments);
  EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.err;
  EXPECT_EQ(count_lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find(GetParam().named), std::string::npos) << run.err;
  EXPECT_EQ(slurp(path("lin.json")), "previous results\n");
}

INSTANTIATE_TEST_SUITE_P(
    Cases, LinearizeBadInput,
    ::testing::Values(
        BadInput{"linearize --frobnicate --json {dir}/lin.json", "--frobnicate"},
        BadInput{"linearize --payload heavy --json {dir}/lin.json", "--payload"},
        BadInput{"linearize --payload -3 --json {dir}/lin.json", "--payload"},
        BadInput{"linearize --payload nan --json {dir}/lin.json", "--payload"},
        // Beyond the range the arm model is built for (was an internal error from Simbody).
        BadInput{"linearize --payload 1e16 --json {dir}/lin.json", "--payload"},
        BadInput{"linearize --payload 100.5 --json {dir}/lin.json", "--payload"},
        BadInput{"linearize --at 1 --json {dir}/lin.json", "--at"},
        BadInput{"linearize --at 1,x --json {dir}/lin.json", "--at"},
        BadInput{"linearize --config {dir}/missing.toml --json {dir}/lin.json", "missing.toml"},
        BadInput{"linearize --config {dir}/bad.toml --json {dir}/lin.json", "bad.toml"},
        BadInput{"linearize --config {dir}/negative.toml --json {dir}/lin.json", "link_mass"},
        BadInput{"linearize --json {dir}/no/such/dir/lin.json", "--json"},
        BadInput{"linearize", "--json"}, BadInput{"frobnicate", "frobnicate"},
        BadInput{"", "subcommand"}),
    [](const ::testing::TestParamInfo<BadInput>& test) {
      return "case" + std::to_string(test.index);
    });

}  // namespace
}  // namespace hinfmc::testing
