// Sweeps and the worst-case search (issue: robustness curves).
// Targets: a 10-point sweep of 100 nlpv trials per point runs at the plain campaign's
// throughput (±10 %); 500 objective evaluations of the worst-case search on nlpv take
// <= 2 s on 2 cores.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "hinfmc/config/config.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/study/campaign_runner.hpp"
#include "hinfmc/study/worst_case.hpp"

namespace {

using namespace hinfmc;

const char* const kCampaign =
    "[campaign]\nseed = 1\ntrials = {TRIALS}\nblock_size = 64\nplants = [\"nlpv\"]\n"
    "scenarios = [\"torque-1\"]\nestimators = [\"hinf\", \"ekf\"]\n"
    "[scenario.torque-1]\nbase = \"paper-1\"\ninput = \"torque\"\n";

std::string campaign_text(int trials) {
  std::string text = kCampaign;
  text.replace(text.find("{TRIALS}"), 8, std::to_string(trials));
  return text;
}

/// Seconds for `run_campaign` of `text` at 2 threads.
double campaign_seconds(const std::string& text) {
  const study::Config config = study::parse_config(text, "bench.toml");
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hinfmc_bench_sweep_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  study::RunOptions options;
  options.out_dir = dir.string();
  options.threads = 2;
  const auto start = std::chrono::steady_clock::now();
  study::run_campaign(config, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::remove_all(dir);
  return seconds;
}

// Each iteration runs the plain campaign of 1000 trials and the 10-point sweep of 100 trials a
// point (the same 1000 trial-cases) back to back; the ratio is taken within the pair.
void BM_SweepVersusPlainCampaign(benchmark::State& state) {
  double plain = 0, sweep = 0;
  for (auto _ : state) {
    plain = campaign_seconds(campaign_text(1000));
    sweep = campaign_seconds(
        campaign_text(100) +
        "[sweep]\nx = { key = \"scenario.torque-1.measurement_noise\", from = 1e-4, to = 1e-1, "
        "points = 10, scale = \"log\" }\n");
  }
  state.counters["plain_trials_per_second"] = 1000 / plain;
  state.counters["sweep_trials_per_second"] = 1000 / sweep;
  state.counters["sweep_over_plain_throughput"] = plain / sweep;
}
BENCHMARK(BM_SweepVersusPlainCampaign)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// 500 evaluations of the H∞ observer's steady-state RMSE over payload and ΔA on nlpv.
void BM_WorstCaseSearch500(benchmark::State& state) {
  const study::Config config = study::parse_config(campaign_text(1), "bench.toml");
  const study::TrialSetup setup = study::prepare_cases(config, -1).setups.front();
  study::TrialWorkspace workspace{sim::Arm(config.arm)};
  study::WorstCaseSettings settings;
  settings.estimator = vocabulary::EstimatorId::Hinf;
  std::tie(settings.payload_lo, settings.payload_hi) = study::payload_range(config.uncertainty);
  settings.delta_a_bound = config.uncertainty.delta_a_bound;
  settings.evaluations = 500;
  double value = 0;
  for (auto _ : state) value = study::search_worst_case(setup, 1, settings, workspace).value;
  state.counters["worst_steady_rmse"] = value;
}
BENCHMARK(BM_WorstCaseSearch500)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
