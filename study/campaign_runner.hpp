#pragma once
// The Monte Carlo campaign engine: seeded OpenMP batches, SQLite storage, resume, shards
// and MPI ranks (DESIGN.md §8–§9).
//
// Algorithm of run_campaign(config, options):
//   design the observer once (Ipopt, serialized) for every distinct Φ gain of the scenarios;
//   the trial indices of this shard: [⌊iT/N⌋, ⌊(i+1)T/N⌋) for --shard i/N;
//   minus those already in the database (--resume);
//   cut into blocks of `block_size` indices; block b belongs to MPI rank b mod K;
//   for each block, in index order:
//     OpenMP threads run every (index, plant, scenario) item of the block, each thread with
//     its own TrialWorkspace (Simbody arm), dynamic scheduling;
//     results are placed by item, not by finishing order;
//     rank 0 commits the block in one transaction (receiving other ranks' blocks in order);
//   a trial that throws is recorded as failed with its reason; the campaign goes on.
// Every trial is a pure function of (config, seed, index), so the stored rows are
// bit-identical for any thread count, shard split, rank count or interruption.
//
// Thread safety: run_campaign() owns all threads it starts; call it from one thread.
#include <cstdint>
#include <string>

#include "study/config.hpp"

namespace hinfmc::study {

struct Shard {
  std::int64_t index = 0;  ///< i in --shard i/N, 0-based
  std::int64_t count = 1;  ///< N
};
/// Parses "i/N" (0 <= i < N); InputError otherwise.
Shard parse_shard(const std::string& text);

struct RunOptions {
  std::string out_dir;
  int threads = 0;  ///< 0: all cores (omp_get_max_threads)
  bool resume = false;
  bool quiet = false;  ///< no progress line (it is also off when stderr is not a terminal)
  Shard shard;
};

enum class RunOutcome { Completed, Interrupted };

/// Runs (or resumes) the campaign into options.out_dir/results.sqlite. InputError for bad
/// input (nothing written); SynthesisFailure when no certified gains exist.
RunOutcome run_campaign(const Config& config, const RunOptions& options);

/// Trial-index range [first, end) of a shard of a campaign of `trials` trials.
std::pair<std::int64_t, std::int64_t> shard_range(std::int64_t trials, const Shard& shard);

}  // namespace hinfmc::study
