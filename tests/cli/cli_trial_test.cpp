// hinfmc trial through the executable: outputs, independent metric recomputation, replay.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "tests/support/cli_runner.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

struct Series {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Series read_csv(const std::string& text) {
  Series series;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::istringstream head(line);
  for (std::string cell; std::getline(head, cell, ',');) series.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    series.rows.push_back(row);
  }
  return series;
}

class TrialCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = scratch_directory("trial"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(TrialCli, MetricsRecomputedFromTheSeriesMatchTheJson) {
  for (const char* plant : {"nlpv", "multibody"}) {
    const fs::path out = dir_ / plant;
    const CliRun run = run_hinfmc(std::string("trial --scenario paper-2 --plant ") + plant +
                                  " --seed 9 --out " + out.string());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.out.find("RMSE"), std::string::npos);
    for (const char* file : {"trial.json", "series.csv", "trial.png", "trial.svg"})
      EXPECT_TRUE(fs::exists(out / file)) << file;
    const auto j = nlohmann::json::parse(slurp((out / "trial.json").string()));
    EXPECT_EQ(j["scenario"], "paper-2");
    EXPECT_EQ(j["plant"], plant);
    EXPECT_EQ(j["seed"], 9);
    for (const char* key : {"payload", "delta_a_norm", "gamma", "diverged"})
      EXPECT_TRUE(j.contains(key)) << key;
    const Series series = read_csv(slurp((out / "series.csv").string()));
    const std::vector<std::string> expected = {"t",       "x1",      "x2",      "x3",      "x4",
                                               "hinf_x1", "hinf_x2", "hinf_x3", "hinf_x4", "ekf_x1",
                                               "ekf_x2",  "ekf_x3",  "ekf_x4"};
    ASSERT_GE(series.header.size(), expected.size());
    EXPECT_TRUE(std::equal(expected.begin(), expected.end(), series.header.begin()));
    ASSERT_EQ(series.rows.size(), 1001u);
    // Two-pass textbook formulas, written independently of model/metric_accumulator.cpp.
    for (const auto& [estimator, offset] : {std::pair{"hinf", 5}, std::pair{"ekf", 9}}) {
      for (int s = 0; s < 4; ++s) {
        const double n = static_cast<double>(series.rows.size());
        double sse = 0, sum = 0, lo = INFINITY, hi = -INFINITY;
        for (const auto& row : series.rows) {
          const double e = row[1 + s] - row[offset + s];
          sse += e * e;
          sum += row[1 + s];
          lo = std::min(lo, row[1 + s]);
          hi = std::max(hi, row[1 + s]);
        }
        const double mean = sum / n;
        double sst = 0;
        for (const auto& row : series.rows) sst += (row[1 + s] - mean) * (row[1 + s] - mean);
        const double rmse = std::sqrt(sse / n);
        const auto& m = j["metrics"][estimator];
        EXPECT_NEAR(m["rmse"][s].get<double>(), rmse, 1e-12) << plant << " " << estimator << s;
        EXPECT_NEAR(m["nrmse"][s].get<double>(), 100 * rmse / (hi - lo), 1e-12);
        EXPECT_NEAR(m["r2"][s].get<double>(), 1 - sse / sst, 1e-12);
      }
    }
  }
}

TEST_F(TrialCli, SameSeedGivesByteIdenticalSeriesAndAnotherSeedDoesNot) {
  auto series = [&](const std::string& seed, const std::string& name) {
    const fs::path out = dir_ / name;
    const CliRun run = run_hinfmc("trial --plant nlpv --seed " + seed + " --out " + out.string());
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return slurp((out / "series.csv").string());
  };
  const std::string a = series("42", "a"), b = series("42", "b"), c = series("43", "c");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST_F(TrialCli, ALongTrialKeepsEverySampleInTheCsvButDrawsAFigureOfBoundedSize) {
  // 10⁵ samples: the SVG drew every one (a 10⁶-sample trial wrote 166 MB); now every k-th,
  // at most 4000 per curve, while series.csv keeps them all.
  const fs::path config = dir_ / "long.toml";
  std::ofstream(config) << "[campaign]\nestimators = [\"hinf\", \"ekf\"]\n"
                           "[scenario.long]\nbase = \"paper-1\"\nduration = 1000.0\n";
  const fs::path out = dir_ / "long";
  const CliRun run = run_hinfmc("trial --config " + config.string() +
                                " --scenario long --plant nlpv --seed 3 --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string csv = slurp((out / "series.csv").string());
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 100002);  // header + 100001 samples
  const auto svg_bytes = fs::file_size(out / "trial.svg");
  EXPECT_LT(svg_bytes, 3u << 20) << svg_bytes;
}

TEST_F(TrialCli, BadInputExitsTwoWithOneLine) {
  for (const std::string& arguments :
       {"trial --scenario paper-3 --out " + dir_.string(),
        "trial --plant rigid --out " + dir_.string(), "trial --seed -1 --out " + dir_.string(),
        "trial --seed 1.5 --out " + dir_.string(), std::string("trial --out /proc/forbidden/x"),
        std::string("trial")}) {
    const CliRun run = run_hinfmc(arguments);
    EXPECT_EQ(run.exit_code, 2) << arguments << ": " << run.err;
    EXPECT_EQ(count_lines(run.err), 1) << run.err;
  }
}

}  // namespace
}  // namespace hinfmc::testing
