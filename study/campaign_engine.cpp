#include "study/campaign_engine.hpp"

#include <omp.h>

#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>

#include "study/block_codec.hpp"

namespace hinfmc::study {

std::string EngineSummary::BriefReport() const {
  char line[256];
  std::snprintf(line, sizeof line, "%lld/%lld blocks, %lld records (%lld failed) in %.2f s: %s",
                static_cast<long long>(blocks_committed), static_cast<long long>(blocks_planned),
                static_cast<long long>(records), static_cast<long long>(failed_records), seconds,
                !storage_error.empty() ? "storage failed"
                : interrupted          ? "interrupted"
                                       : "completed");
  std::string report = line;
  if (!storage_error.empty()) report += " (" + storage_error + ")";
  return report;
}

namespace {

std::vector<TrialRecord> compute_block(const std::vector<std::int64_t>& indices,
                                       const std::vector<CaseLabel>& cases,
                                       const TrialFunction& trial, const EngineOptions& options) {
  std::vector<TrialItem> items;
  for (std::int64_t index : indices)
    for (std::size_t c = 0; c < cases.size(); ++c) items.push_back({index, c});
  std::vector<TrialRecord> records(items.size());
#pragma omp parallel for num_threads(options.threads) schedule(dynamic, 1)
  for (std::size_t k = 0; k < items.size(); ++k) {
    const int thread = omp_get_thread_num();
    TrialRecord& r = records[k];
    r.trial = items[k].trial;
    r.plant = cases[items[k].case_index].plant;
    r.scenario = cases[items[k].case_index].scenario;
    r.measurement = cases[items[k].case_index].measurement;
    r.sweep_point = cases[items[k].case_index].sweep_point;
    const auto start = std::chrono::steady_clock::now();
    try {
      trial(items[k], thread, r);
    } catch (const std::exception& error) {
      r.failed = true;
      r.reason = error.what();
      r.result = TrialResult{};
      r.series.clear();
      if (options.on_trial_failure) options.on_trial_failure(thread);
    }
    r.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return records;
}

}  // namespace

EngineSummary run_trials(const BlockPlan& plan, const std::vector<CaseLabel>& cases,
                         const TrialFunction& trial, ResultSink& sink, const EngineOptions& options,
                         const MpiContext& mpi) {
  if (options.threads < 1)
    throw std::logic_error("run_trials: EngineOptions::threads must be >= 1");
  const auto start = std::chrono::steady_clock::now();
  EngineSummary summary;
  summary.blocks_planned = plan.blocks();
  const bool root = mpi.rank() == 0;
  // Counted on the writer thread, read after it joined.
  std::int64_t committed_blocks = 0, committed_records = 0, failed = 0;
  std::unique_ptr<BlockWriter> writer;
  if (root)
    writer = std::make_unique<BlockWriter>(sink, [&](const std::vector<TrialRecord>& block) {
      ++committed_blocks;
      committed_records += static_cast<std::int64_t>(block.size());
      for (const TrialRecord& r : block) failed += r.failed;
      if (options.on_block_committed) options.on_block_committed(block);
    });
  for (std::int64_t b = 0; b < plan.blocks(); ++b) {
    const int owner = BlockPlan::owner(b, mpi.size());
    if (owner != mpi.rank() && !root) continue;
    if (writer && writer->failed()) break;
    std::vector<TrialRecord> records;
    if (owner == mpi.rank())
      records = compute_block(plan.block(b), cases, trial, options);
    else
      records = decode_block(mpi.receive(owner, static_cast<int>(b + 1)));
    if (!root) {
      mpi.send(0, static_cast<int>(b + 1), encode_block(records));
      continue;
    }
    writer->push(std::move(records));
    if (!mpi.active() && options.stop_requested && options.stop_requested()) {
      summary.interrupted = b + 1 < plan.blocks();
      break;
    }
  }
  if (writer) summary.storage_error = writer->finish();
  summary.blocks_committed = committed_blocks;
  summary.records = committed_records;
  summary.failed_records = failed;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace hinfmc::study
