// Campaign throughput (trials per second) at 1 and 2 threads for each plant: the whole
// engine — design, OpenMP blocks, SQLite commits, summary — as `hinfmc run --quiet` runs it,
// minus the report. Issue 5 target: 2-thread speed-up >= 1.9x.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "hinfmc/config/config.hpp"
#include "hinfmc/study/campaign_runner.hpp"

namespace {

using namespace hinfmc;

// One campaign of `plant` at `threads` threads; returns trials per second (wall time).
double campaign_throughput(study::PlantKind plant, int threads) {
  study::Config config = study::default_config();
  config.campaign.plants = {plant};
  // 120 multibody trials: with rk4 (issue 15) a multibody trial costs a quarter of what it
  // did, and 40 would measure the serial design as much as the engine.
  config.campaign.trials = plant == study::PlantKind::Nlpv ? 4000 : 120;
  config.campaign.block_size = plant == study::PlantKind::Nlpv ? 64 : 8;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("hinfmc_bench_campaign_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  study::RunOptions options;
  options.out_dir = dir.string();
  options.threads = threads;
  const auto start = std::chrono::steady_clock::now();
  study::run_campaign(config, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::remove_all(dir);
  return static_cast<double>(config.campaign.trials * config.campaign.scenarios.size()) / seconds;
}

// Each iteration runs the campaign at 1 thread and then at 2, back to back, and reports both
// throughputs and their ratio. The speed-up of a repetition is the ratio within that pair:
// on a shared machine the neighbours' load drifts over minutes, and a ratio of medians
// taken a minute apart measures that drift as much as the engine.
void BM_CampaignSpeedup(benchmark::State& state) {
  const auto plant = static_cast<study::PlantKind>(state.range(0));
  double one = 0, two = 0;
  for (auto _ : state) {
    one = campaign_throughput(plant, 1);
    two = campaign_throughput(plant, 2);
  }
  state.counters["one_thread_trials_per_second"] = one;
  state.counters["two_threads_trials_per_second"] = two;
  state.counters["speedup"] = two / one;
  state.SetLabel(study::to_string(plant));
}
BENCHMARK(BM_CampaignSpeedup)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
