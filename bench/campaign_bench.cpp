// Campaign throughput (trials per second) at 1 and 2 threads for each plant: the whole
// engine — design, OpenMP blocks, SQLite commits, summary — as `hinfmc run --quiet` runs it,
// minus the report. Issue 5 target: 2-thread speed-up >= 1.9x.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "study/campaign_runner.hpp"
#include "study/config.hpp"

namespace {

using namespace hinfmc;

void BM_CampaignThroughput(benchmark::State& state) {
  const auto plant = static_cast<study::PlantKind>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  study::Config config = study::default_config();
  config.campaign.plants = {plant};
  config.campaign.trials = plant == study::PlantKind::Nlpv ? 4000 : 40;
  config.campaign.block_size = plant == study::PlantKind::Nlpv ? 64 : 8;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("hinfmc_bench_campaign_" + std::to_string(::getpid()));
  double trials = 0;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    study::RunOptions options;
    options.out_dir = dir.string();
    options.threads = threads;
    options.quiet = true;
    study::run_campaign(config, options);
    trials += static_cast<double>(config.campaign.trials * config.campaign.scenarios.size());
  }
  std::filesystem::remove_all(dir);
  state.counters["trials_per_second"] = benchmark::Counter(trials, benchmark::Counter::kIsRate);
  state.SetLabel(study::to_string(plant) + ", " + std::to_string(threads) + " thread(s)");
}
BENCHMARK(BM_CampaignThroughput)
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
