#include "hinfmc/engine/campaign_engine.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>
#include <thread>

#include "hinfmc/engine/block_codec.hpp"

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

/// A block's records; `stopped` when stop_requested() ended it early, in which case the
/// records are those of its leading trial indices whose every case finished (a trial index
/// is committed whole or not at all).
struct ComputedBlock {
  std::vector<TrialRecord> records;
  bool stopped = false;
};

ComputedBlock compute_block(const std::vector<std::int64_t>& indices,
                            const std::vector<CaseLabel>& cases, const BatchTrialFunction& trial,
                            const EngineOptions& options) {
  const std::size_t n_cases = cases.size();
  std::vector<TrialRecord> records(indices.size() * n_cases);
  // A batch: `count` consecutive indices of the block from `first`, on one case. Batches are
  // listed index-major, so threads finish the block's first indices first.
  struct Batch {
    std::size_t first, count, case_index;
  };
  std::vector<Batch> batches;
  std::size_t widest = 1;
  for (const CaseLabel& c : cases)
    widest = std::max(widest, static_cast<std::size_t>(c.batch_width));
  for (std::size_t first = 0; first < indices.size(); first += widest)
    for (std::size_t c = 0; c < n_cases; ++c) {
      const auto width = static_cast<std::size_t>(std::max(1, cases[c].batch_width));
      const std::size_t end = std::min(indices.size(), first + widest);
      for (std::size_t from = first; from < end; from += width)
        batches.push_back({from, std::min(width, end - from), c});
    }
  // Polled before every batch, so a signal is honoured within one batch's time.
  std::vector<std::uint8_t> skipped(records.size(), 0);
#pragma omp parallel for num_threads(options.threads) schedule(dynamic, 1)
  for (std::size_t b = 0; b < batches.size(); ++b) {
    const Batch& batch = batches[b];
    std::vector<TrialItem> items;
    std::vector<TrialRecord*> batch_records;
    for (std::size_t i = batch.first; i < batch.first + batch.count; ++i) {
      const std::size_t slot = i * n_cases + batch.case_index;
      items.push_back({indices[i], batch.case_index});
      batch_records.push_back(&records[slot]);
    }
    if (options.stop_requested && options.stop_requested()) {
      for (std::size_t i = batch.first; i < batch.first + batch.count; ++i)
        skipped[i * n_cases + batch.case_index] = 1;
      continue;
    }
    const int thread = omp_get_thread_num();
    const CaseLabel& label = cases[batch.case_index];
    for (std::size_t i = 0; i < items.size(); ++i) {
      TrialRecord& r = *batch_records[i];
      r.trial = items[i].trial;
      r.plant = label.plant;
      r.scenario = label.scenario;
      r.measurement = label.measurement;
      r.sweep_point = label.sweep_point;
    }
    const auto start = std::chrono::steady_clock::now();
    try {
      trial(items, thread, batch_records);
    } catch (const std::exception& error) {
      for (TrialRecord* r : batch_records) {
        r->failed = true;
        r->reason = error.what();
        r->result = TrialResult{};
        r->series.clear();
      }
      if (options.on_trial_failure) options.on_trial_failure(thread);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (TrialRecord* r : batch_records)
      r->wall_seconds = seconds / static_cast<double>(batch_records.size());
  }
  ComputedBlock block;
  const std::size_t first_skipped =
      static_cast<std::size_t>(std::find(skipped.begin(), skipped.end(), 1) - skipped.begin());
  block.stopped = first_skipped < records.size();
  // Whole trial indices only: cut at the start of the index the first skipped item is of.
  const std::size_t kept = n_cases == 0 ? 0 : first_skipped / n_cases * n_cases;
  records.resize(block.stopped ? kept : records.size());
  block.records = std::move(records);
  return block;
}

// Under MPI a rank's block message is a one-byte header, kStopped when its sender stopped
// after this (possibly partial, possibly empty) block and sends no more, then the records.
constexpr std::uint8_t kMore = 0, kStopped = 1;
// The tag of every block message (rank → 0), and of rank 0's notice that it stopped
// (0 → rank); tag 0 carries the plan. Fixed tags: a per-block tag would pass MPI_TAG_UB
// (2²³ with UCX, 32767 guaranteed) at the 10⁷ blocks a 10⁸-trial campaign has.
constexpr int kBlockTag = 1;
constexpr int kStopNoticeTag = 2;

std::vector<std::uint8_t> block_message(const std::vector<TrialRecord>& records, bool stopped) {
  std::vector<std::uint8_t> bytes = encode_block(records);
  bytes.insert(bytes.begin(), stopped ? kStopped : kMore);
  return bytes;
}

ComputedBlock read_block_message(const std::vector<std::uint8_t>& bytes) {
  if (bytes.empty()) throw std::runtime_error("an empty block message");
  ComputedBlock block;
  block.stopped = bytes.front() == kStopped;
  block.records = decode_block(std::vector<std::uint8_t>(bytes.begin() + 1, bytes.end()));
  return block;
}

}  // namespace

EngineSummary run_trials(const BlockPlan& plan, const std::vector<CaseLabel>& cases,
                         const TrialFunction& trial, ResultSink& sink, const EngineOptions& options,
                         const MpiContext& mpi) {
  std::vector<CaseLabel> single = cases;
  for (CaseLabel& c : single) c.batch_width = 1;
  const BatchTrialFunction one_at_a_time = [&trial](const std::vector<TrialItem>& items, int thread,
                                                    const std::vector<TrialRecord*>& records) {
    trial(items.front(), thread, *records.front());
  };
  return run_trials(plan, single, one_at_a_time, sink, options, mpi);
}

EngineSummary run_trials(const BlockPlan& plan, const std::vector<CaseLabel>& cases,
                         const BatchTrialFunction& trial, ResultSink& sink,
                         const EngineOptions& options, const MpiContext& mpi) {
  if (options.threads < 1)
    throw std::logic_error("run_trials: EngineOptions::threads must be >= 1");
  const auto start = std::chrono::steady_clock::now();
  EngineSummary summary;
  summary.blocks_planned = plan.blocks();
  const bool root = mpi.rank() == 0;
  // Counted on the writer thread, read after it joined.
  std::int64_t committed_blocks = 0, committed_records = 0, failed = 0;
  std::unique_ptr<BlockWriter> writer;
  bool notice_sent = false;
  if (root)
    writer = std::make_unique<BlockWriter>(sink, [&](const std::vector<TrialRecord>& block) {
      ++committed_blocks;
      committed_records += static_cast<std::int64_t>(block.size());
      for (const TrialRecord& r : block) failed += r.failed;
      if (options.on_block_committed) options.on_block_committed(block);
    });
  const auto stop_requested = [&] { return options.stop_requested && options.stop_requested(); };
  bool interrupted = false;
  if (!root) {
    // A rank's blocks go to rank 0 (one tag: MPI keeps one sender's messages in order). It
    // stops at its own signal or at rank 0's notice, both checked before every batch — the
    // notice by OpenMP thread 0, the MPI thread under MPI_THREAD_FUNNELED — and says so in
    // the message of the block it stopped in.
    std::atomic<bool> noticed{false};
    EngineOptions computing = options;
    computing.stop_requested = [&] {
      if (!noticed && omp_get_thread_num() == 0 && mpi.poll(0, kStopNoticeTag)) noticed = true;
      return noticed || stop_requested();
    };
    for (std::int64_t b = mpi.rank(); b < plan.blocks(); b += mpi.size()) {
      ComputedBlock block;
      if (computing.stop_requested())
        block.stopped = true;
      else
        block = compute_block(plan.block(b), cases, trial, computing);
      mpi.send(0, kBlockTag, block_message(block.records, block.stopped));
      if ((interrupted = block.stopped)) break;
    }
  } else {
    // Rank 0 commits blocks in order: its own, and the others' as they arrive. It stops at
    // its own signal (also while it waits for another rank's block), a storage failure, or
    // another rank's stopped message.
    std::vector<bool> rank_stopped(static_cast<std::size_t>(mpi.size()), false);
    const auto arrived = [&](int owner) {
      while (!mpi.poll(owner, kBlockTag)) {
        if (stop_requested()) return false;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      return true;
    };
    std::int64_t b = 0;
    for (; b < plan.blocks(); ++b) {
      if (writer->failed()) break;
      const int owner = BlockPlan::owner(b, mpi.size());
      if (owner != 0 && !arrived(owner)) {
        interrupted = true;  // block b is not received: the drain below takes it
        break;
      }
      ComputedBlock block = owner == 0 ? compute_block(plan.block(b), cases, trial, options)
                                       : read_block_message(mpi.receive(owner, kBlockTag));
      if (block.stopped && owner != 0) rank_stopped[static_cast<std::size_t>(owner)] = true;
      const bool whole = block.records.size() == plan.block(b).size() * cases.size();
      const bool stop = block.stopped || stop_requested();
      if (!block.records.empty()) writer->push(std::move(block.records));
      if (stop) {
        // A stop after the last block's last trial has nothing left to interrupt.
        interrupted = !(whole && b + 1 == plan.blocks());
        ++b;
        break;
      }
    }
    if (mpi.active() && b < plan.blocks()) {
      // Tell every rank, then take (and drop) what the ones still computing send until each
      // says it stopped or has no block left: no rank is left blocked in a send. (The
      // notices are empty messages, which MPI implementations send eagerly.)
      for (int r = 1; r < mpi.size(); ++r) mpi.send(r, kStopNoticeTag, {});
      for (; b < plan.blocks(); ++b) {
        const int owner = BlockPlan::owner(b, mpi.size());
        if (owner == 0 || rank_stopped[static_cast<std::size_t>(owner)]) continue;
        if (read_block_message(mpi.receive(owner, kBlockTag)).stopped)
          rank_stopped[static_cast<std::size_t>(owner)] = true;
      }
      notice_sent = true;
    }
    summary.storage_error = writer->finish();
  }
  // Every rank learns how the run ended: a storage failure on rank 0 is every rank's
  // failure (exit 1 everywhere), else a stop on any rank is every rank's interruption. A
  // rank rank 0 sent the notice reads it now if it has not yet (nothing is left unmatched
  // at MPI_Finalize).
  const bool stored = mpi.all(summary.storage_error.empty());
  if (!stored && !root) summary.storage_error = "rank 0 could not store the trials";
  summary.interrupted = stored && !mpi.all(!interrupted);
  if (mpi.active() && !mpi.all(!notice_sent) && !root) mpi.receive(0, kStopNoticeTag);
  summary.blocks_committed = committed_blocks;
  summary.records = committed_records;
  summary.failed_records = failed;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace hinfmc::study
