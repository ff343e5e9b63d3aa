#pragma once
// The Monte Carlo engine, in the manner of Drake's MonteCarloSimulation: it knows nothing of
// arms, estimators or SQLite (a record's result is opaque to it). It is handed the trial indices to
// run, the cases each index runs on, a trial function and a result sink, and returns a summary.
//
// Algorithm of run_trials(plan, cases, trial, sink, options, mpi):
//   for each block b of the plan, in order (block b belongs to MPI rank b mod K):
//     the block's (index, case) items are cut into batches: runs of at most the case's
//     batch_width consecutive indices of the block on one case;
//     the owner's OpenMP threads (dynamic scheduling) run every batch:
//     trial(items, thread, records); a batch that throws records each of its trials as
//     failed with the exception's message, and options.on_trial_failure(thread) is called;
//     records are placed by item (index order, then case order), never by finishing order;
//     rank 0 receives other ranks' blocks in block order (block_codec.hpp) and hands each
//     block to the sink on the writer thread (block_writer.hpp), which then calls
//     options.on_block_committed;
//   options.stop_requested() is polled before every batch: once true, the block's remaining
//   batches are skipped, its leading whole trial indices are committed, and the run ends
//   (under MPI each rank polls its own; a rank that stops says so in its block message,
//   and rank 0 then sends every rank a stop notice and drains what they still send);
//   a sink that throws ends the run; its message is the summary's storage_error.
// Every record is a pure function of its item when the trial function is, so what the sink
// receives is identical for any thread count, rank count or interruption.
//
// Thread safety: call run_trials() from one thread. The trial function is called
// concurrently from `threads` threads (thread = 0..threads−1, each with its own slot); the
// sink and on_block_committed only from the writer thread; stop_requested from any of them.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hinfmc/engine/block_plan.hpp"
#include "hinfmc/engine/block_writer.hpp"
#include "hinfmc/engine/mpi_context.hpp"
#include "hinfmc/model/trial_record.hpp"

namespace hinfmc::study {

/// One unit of work: a trial index on one of the cases.
struct TrialItem {
  std::int64_t trial = 0;
  std::size_t case_index = 0;
};

/// The names a case's records carry (the engine does not interpret them), and how many of
/// its trial indices one call of the trial function takes.
struct CaseLabel {
  std::string plant, scenario, measurement;
  std::int64_t sweep_point = -1;  ///< -1 in a plain campaign
  int batch_width = 1;            ///< >= 1
};

/// Fills record.result (and record.series) for the item; record.trial, plant and scenario
/// are set before the call, failed/reason/wall_seconds by the engine.
using TrialFunction = std::function<void(const TrialItem& item, int thread, TrialRecord& record)>;

/// The same for a batch: items of one case with consecutive indices of a block, at most
/// the case's batch_width; records[i] belongs to items[i]. It may record a trial as failed
/// itself (failed, reason); throwing fails the whole batch. wall_seconds is the batch's
/// time shared equally.
using BatchTrialFunction = std::function<void(const std::vector<TrialItem>& items, int thread,
                                              const std::vector<TrialRecord*>& records)>;

struct EngineOptions {
  int threads = 1;  ///< OpenMP threads, >= 1
  /// Called after a trial threw, on its thread (e.g. to rebuild that thread's workspace).
  std::function<void(int thread)> on_trial_failure;
  /// Called on the writer thread after the sink accepted a block.
  std::function<void(const std::vector<TrialRecord>& block)> on_block_committed;
  /// Polled before every batch, concurrently from the engine's threads (read a flag); true
  /// ends the run within one batch's time (at most the widest batch_width trials).
  std::function<bool()> stop_requested;
};

/// What a run did, in the manner of Ceres' Solver::Summary.
struct EngineSummary {
  std::int64_t blocks_planned = 0, blocks_committed = 0;
  std::int64_t records = 0, failed_records = 0;  ///< committed by this process
  bool interrupted = false;   ///< stop_requested (on any rank) ended it before the last trial
  std::string storage_error;  ///< the sink's error when it failed ("" otherwise)
  double seconds = 0;

  bool completed() const { return !interrupted && storage_error.empty(); }
  /// One line: "12/12 blocks, 192 records (0 failed) in 0.41 s: completed".
  std::string BriefReport() const;
};

EngineSummary run_trials(const BlockPlan& plan, const std::vector<CaseLabel>& cases,
                         const BatchTrialFunction& trial, ResultSink& sink,
                         const EngineOptions& options, const MpiContext& mpi);
/// The same with one item per call (every case's batch_width taken as 1).
EngineSummary run_trials(const BlockPlan& plan, const std::vector<CaseLabel>& cases,
                         const TrialFunction& trial, ResultSink& sink, const EngineOptions& options,
                         const MpiContext& mpi);

}  // namespace hinfmc::study
