// The Monte Carlo engine in process, with a fake trial function and a recording sink: blocks
// reach the sink in order and on the writer thread, items in (index, case) order for any
// thread count, a trial that throws is a failed record and the run goes on, a failing sink
// or a stop request ends the run after what was committed; the block plan, resume and shard
// arithmetic; the MPI codec round trip.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/engine/block_codec.hpp"
#include "hinfmc/engine/block_plan.hpp"
#include "hinfmc/engine/campaign_engine.hpp"

namespace hinfmc::study {
namespace {

const std::vector<CaseLabel> kCases = {{"nlpv", "paper-1", "full"},
                                       {"multibody", "paper-2", "angles"}};

/// A pure function of the item, slow enough on some items for threads to finish out of order.
void fake_trial(const TrialItem& item, int, TrialRecord& record) {
  if ((item.trial + static_cast<std::int64_t>(item.case_index)) % 3 == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  record.result.payload =
      10.0 * static_cast<double>(item.trial) + static_cast<double>(item.case_index);
  record.result.l2_gain = std::sqrt(static_cast<double>(item.trial) + 0.5);
}

class RecordingSink final : public ResultSink {
 public:
  void write_block(const std::vector<TrialRecord>& records) override {
    std::lock_guard<std::mutex> lock(mutex_);
    thread_ids.push_back(std::this_thread::get_id());
    if (fail_at >= 0 && static_cast<std::int64_t>(blocks.size()) == fail_at)
      throw std::runtime_error("disk full (test)");
    blocks.push_back(records);
  }
  std::int64_t fail_at = -1;
  std::vector<std::vector<TrialRecord>> blocks;
  std::vector<std::thread::id> thread_ids;

 private:
  std::mutex mutex_;
};

EngineSummary run(const BlockPlan& plan, const TrialFunction& trial, RecordingSink& sink,
                  EngineOptions options = {}) {
  return run_trials(plan, kCases, trial, sink, options, MpiContext::instance());
}

TEST(Engine, BlocksArriveInOrderWithItemsInIndexThenCaseOrderForAnyThreadCount) {
  const BlockPlan plan(pending_trials(0, 23, {}), 5);
  std::vector<std::vector<std::vector<TrialRecord>>> by_threads;
  for (int threads : {1, 2, 3}) {
    RecordingSink sink;
    EngineOptions options;
    options.threads = threads;
    const EngineSummary summary = run(plan, fake_trial, sink, options);
    EXPECT_TRUE(summary.completed()) << summary.BriefReport();
    EXPECT_EQ(summary.blocks_planned, 5);
    EXPECT_EQ(summary.blocks_committed, 5);
    EXPECT_EQ(summary.records, 23 * 2);
    ASSERT_EQ(sink.blocks.size(), 5u);
    std::int64_t expected_trial = 0;
    for (const auto& block : sink.blocks)
      for (std::size_t k = 0; k < block.size(); k += 2) {
        EXPECT_EQ(block[k].trial, expected_trial);
        EXPECT_EQ(block[k].plant, "nlpv");
        EXPECT_EQ(block[k + 1].trial, expected_trial);
        EXPECT_EQ(block[k + 1].scenario, "paper-2");
        EXPECT_EQ(block[k + 1].result.payload, 10.0 * expected_trial + 1);
        ++expected_trial;
      }
    EXPECT_EQ(expected_trial, 23);
    by_threads.push_back(sink.blocks);
  }
  // Bit for bit the same records whatever the thread count (wall times aside).
  for (std::size_t t = 1; t < by_threads.size(); ++t)
    for (std::size_t b = 0; b < by_threads[0].size(); ++b)
      for (std::size_t k = 0; k < by_threads[0][b].size(); ++k) {
        const TrialResult &a = by_threads[0][b][k].result, &c = by_threads[t][b][k].result;
        EXPECT_EQ(std::memcmp(&a.payload, &c.payload, sizeof(double)), 0);
        EXPECT_EQ(std::memcmp(&a.l2_gain, &c.l2_gain, sizeof(double)), 0);
      }
}

TEST(Engine, TheSinkRunsOnTheWriterThreadNotTheCallers) {
  RecordingSink sink;
  run(BlockPlan(pending_trials(0, 6, {}), 2), fake_trial, sink);
  ASSERT_EQ(sink.thread_ids.size(), 3u);
  for (const auto& id : sink.thread_ids) {
    EXPECT_NE(id, std::this_thread::get_id());
    EXPECT_EQ(id, sink.thread_ids[0]);
  }
}

TEST(Engine, ATrialThatThrowsIsAFailedRecordAndTheRunGoesOn) {
  RecordingSink sink;
  std::atomic<int> failures{0};
  EngineOptions options;
  options.threads = 2;
  options.on_trial_failure = [&](int thread) {
    EXPECT_GE(thread, 0);
    EXPECT_LT(thread, 2);
    ++failures;
  };
  const TrialFunction trial = [](const TrialItem& item, int thread, TrialRecord& record) {
    record.series.push_back({});
    if (item.trial == 3 && item.case_index == 1) throw std::runtime_error("Simbody: step failed");
    fake_trial(item, thread, record);
  };
  const EngineSummary summary = run(BlockPlan(pending_trials(0, 8, {}), 4), trial, sink, options);
  EXPECT_TRUE(summary.completed());
  EXPECT_EQ(summary.failed_records, 1);
  EXPECT_EQ(failures.load(), 1);
  const TrialRecord& failed = sink.blocks[0][3 * 2 + 1];
  EXPECT_TRUE(failed.failed);
  EXPECT_EQ(failed.reason, "Simbody: step failed");
  EXPECT_TRUE(failed.series.empty());
  EXPECT_EQ(failed.result.payload, 0);
  EXPECT_FALSE(sink.blocks[1][0].failed);
  EXPECT_EQ(sink.blocks[1][0].result.payload, 40);
}

TEST(Engine, AFailingSinkEndsTheRunAfterTheCommittedBlocks) {
  RecordingSink sink;
  sink.fail_at = 2;
  std::atomic<int> calls{0};
  const TrialFunction trial = [&](const TrialItem& item, int thread, TrialRecord& record) {
    ++calls;
    fake_trial(item, thread, record);
  };
  const EngineSummary summary = run(BlockPlan(pending_trials(0, 40, {}), 2), trial, sink);
  EXPECT_FALSE(summary.completed());
  EXPECT_EQ(summary.storage_error, "disk full (test)");
  EXPECT_EQ(summary.blocks_committed, 2);
  EXPECT_EQ(sink.blocks.size(), 2u);
  // At most the two queued blocks and the one in flight are computed past the failure.
  EXPECT_LE(calls.load(), (2 + 4) * 2 * 2);
  EXPECT_NE(summary.BriefReport().find("storage failed"), std::string::npos);
}

TEST(Engine, AStopRequestEndsTheRunWithinATrialCommittingWholeTrialIndicesOnly) {
  // 2 cases, blocks of 2 trials (4 items). The stop comes once 6 items are computed, inside
  // block 1 (trials 2..3): trial 2 is whole (items 4, 5), trial 3 is not (or not started).
  for (int threads : {1, 2}) {
    RecordingSink sink;
    std::atomic<int> computed{0};
    EngineOptions options;
    options.threads = threads;
    options.stop_requested = [&] { return computed.load() >= 6; };
    const TrialFunction counting = [&](const TrialItem& item, int thread, TrialRecord& r) {
      fake_trial(item, thread, r);
      ++computed;
    };
    const EngineSummary summary =
        run(BlockPlan(pending_trials(0, 10, {}), 2), counting, sink, options);
    EXPECT_TRUE(summary.interrupted);
    ASSERT_GE(sink.blocks.size(), 2u);
    ASSERT_EQ(sink.blocks.size(), 2u) << threads;
    EXPECT_EQ(sink.blocks[0].size(), 4u);
    // The second block: whole trial indices only, each with both cases, in order.
    const std::vector<TrialRecord>& partial = sink.blocks[1];
    ASSERT_EQ(partial.size() % kCases.size(), 0u);
    EXPECT_LT(partial.size(), 4u) << threads;
    for (std::size_t k = 0; k < partial.size(); ++k) {
      EXPECT_EQ(partial[k].trial, 2 + static_cast<std::int64_t>(k / 2));
      EXPECT_EQ(partial[k].scenario, kCases[k % 2].scenario);
    }
    // A stop that never comes: nothing is skipped.
    RecordingSink all;
    options.stop_requested = [] { return false; };
    EXPECT_FALSE(
        run(BlockPlan(pending_trials(0, 10, {}), 2), fake_trial, all, options).interrupted);
    EXPECT_EQ(all.blocks.size(), 5u);
  }
}

/// Batches of consecutive indices of one case: each record from fake_trial, and every batch
/// checked for what the engine promises (one case, consecutive indices, at most its width).
std::vector<CaseLabel> batched_cases() {
  std::vector<CaseLabel> cases = kCases;
  cases[0].batch_width = 4;  // nlpv: batches of 4; multibody alone
  return cases;
}

BatchTrialFunction batched_fake(std::atomic<int>& bad_batches, std::atomic<int>& calls) {
  return [&](const std::vector<TrialItem>& items, int thread,
             const std::vector<TrialRecord*>& records) {
    ++calls;
    const std::size_t width = items.front().case_index == 0 ? 4 : 1;
    bool good = !items.empty() && items.size() <= width && items.size() == records.size();
    for (std::size_t i = 0; i < items.size(); ++i) {
      good = good && items[i].case_index == items.front().case_index &&
             items[i].trial == items.front().trial + static_cast<std::int64_t>(i) &&
             records[i]->trial == items[i].trial;
      fake_trial(items[i], thread, *records[i]);
    }
    if (!good) ++bad_batches;
  };
}

TEST(Engine, BatchesOfMixedWidthsPlaceEveryRecordAsOneItemAtATimeDoes) {
  const BlockPlan plan(pending_trials(0, 23, {}), 5);
  RecordingSink single;
  run(plan, fake_trial, single);
  for (int threads : {1, 2, 3}) {
    RecordingSink sink;
    EngineOptions options;
    options.threads = threads;
    std::atomic<int> bad{0}, calls{0};
    const EngineSummary summary = run_trials(plan, batched_cases(), batched_fake(bad, calls), sink,
                                             options, MpiContext::instance());
    EXPECT_TRUE(summary.completed());
    EXPECT_EQ(bad.load(), 0);
    // Blocks of 5 indices: nlpv in batches of 4 + 1, multibody one at a time.
    EXPECT_EQ(calls.load(), 5 * 2 - 1 + 23) << threads;  // the last block holds 3 indices
    ASSERT_EQ(sink.blocks.size(), single.blocks.size());
    for (std::size_t b = 0; b < sink.blocks.size(); ++b) {
      ASSERT_EQ(sink.blocks[b].size(), single.blocks[b].size());
      for (std::size_t k = 0; k < sink.blocks[b].size(); ++k) {
        const TrialRecord &x = sink.blocks[b][k], &y = single.blocks[b][k];
        EXPECT_EQ(x.trial, y.trial);
        EXPECT_EQ(x.plant, y.plant);
        EXPECT_EQ(x.scenario, y.scenario);
        EXPECT_EQ(x.result.payload, y.result.payload);
        EXPECT_GT(x.wall_seconds, 0.0);
      }
    }
  }
}

TEST(Engine, ABatchThatThrowsFailsEachOfItsTrialsAndNoOther) {
  RecordingSink sink;
  std::atomic<int> failures{0};
  EngineOptions options;
  options.threads = 2;
  options.on_trial_failure = [&](int) { ++failures; };
  const BatchTrialFunction trial = [](const std::vector<TrialItem>& items, int thread,
                                      const std::vector<TrialRecord*>& records) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      records[i]->series.push_back({});
      fake_trial(items[i], thread, *records[i]);
    }
    if (items.front().case_index == 0 && items.front().trial == 4)
      throw std::runtime_error("lane set-up failed");
  };
  const EngineSummary summary = run_trials(BlockPlan(pending_trials(0, 12, {}), 8), batched_cases(),
                                           trial, sink, options, MpiContext::instance());
  EXPECT_EQ(summary.failed_records, 4);
  EXPECT_EQ(failures.load(), 1);
  for (const auto& block : sink.blocks)
    for (const TrialRecord& r : block) {
      const bool in_batch = r.plant == "nlpv" && r.trial >= 4 && r.trial < 8;
      EXPECT_EQ(r.failed, in_batch) << r.plant << " " << r.trial;
      if (!in_batch) continue;
      EXPECT_EQ(r.reason, "lane set-up failed");
      EXPECT_TRUE(r.series.empty());
      EXPECT_EQ(r.result.payload, 0);
    }
}

TEST(Engine, AStopRequestInsideBatchesStillCommitsWholeTrialIndicesOnly) {
  // Blocks of 8 indices: nlpv batches of 4, multibody single. The stop comes after 5 calls,
  // inside block 0; what is committed is a prefix of whole indices, each with both cases.
  for (int threads : {1, 2}) {
    RecordingSink sink;
    std::atomic<int> bad{0}, calls{0};
    EngineOptions options;
    options.threads = threads;
    options.stop_requested = [&] { return calls.load() >= 5; };
    const EngineSummary summary =
        run_trials(BlockPlan(pending_trials(0, 24, {}), 8), batched_cases(),
                   batched_fake(bad, calls), sink, options, MpiContext::instance());
    EXPECT_TRUE(summary.interrupted);
    EXPECT_EQ(bad.load(), 0);
    ASSERT_EQ(sink.blocks.size(), 1u) << threads;
    const std::vector<TrialRecord>& partial = sink.blocks[0];
    ASSERT_EQ(partial.size() % 2, 0u);
    EXPECT_LT(partial.size(), 16u);
    for (std::size_t k = 0; k < partial.size(); ++k) {
      EXPECT_EQ(partial[k].trial, static_cast<std::int64_t>(k / 2)) << threads;
      EXPECT_EQ(partial[k].plant, kCases[k % 2].plant);
      EXPECT_EQ(partial[k].result.payload, 10.0 * static_cast<double>(k / 2) + (k % 2));
    }
  }
}

TEST(BlockPlan, ResumeSkipsDoneIndicesAndBlocksCoverTheRestInOrder) {
  const TrialRanges done = TrialRanges::of({25, 10, 13, 14, 19, 13});
  EXPECT_EQ(done.ranges(), (std::vector<std::pair<std::int64_t, std::int64_t>>{
                               {10, 11}, {13, 15}, {19, 20}, {25, 26}}));
  EXPECT_EQ(done.count(), 5);
  EXPECT_TRUE(done.contains(14));
  EXPECT_FALSE(done.contains(15));
  EXPECT_FALSE(done.contains(9));
  const TrialRanges todo = pending_trials(10, 20, done);
  EXPECT_EQ(todo.indices(), (std::vector<std::int64_t>{11, 12, 15, 16, 17, 18}));
  const BlockPlan plan(todo, 4);
  ASSERT_EQ(plan.blocks(), 2);
  EXPECT_EQ(plan.block(0), (std::vector<std::int64_t>{11, 12, 15, 16}));
  EXPECT_EQ(plan.block(1), (std::vector<std::int64_t>{17, 18}));
  EXPECT_EQ(BlockPlan::owner(5, 3), 2);
  EXPECT_EQ(BlockPlan(TrialRanges{}, 3).blocks(), 0);
}

TEST(BlockPlan, RangesAgreeWithABruteForceSetAndHoldHugeCampaignsInOneRange) {
  std::mt19937_64 random(7);
  for (int round = 0; round < 200; ++round) {
    const std::int64_t first = static_cast<std::int64_t>(random() % 20);
    const std::int64_t end = first + static_cast<std::int64_t>(random() % 60);
    std::vector<std::int64_t> stored;
    std::set<std::int64_t> brute;
    for (int k = 0; k < static_cast<int>(random() % 40); ++k) {
      stored.push_back(static_cast<std::int64_t>(random() % 90));
      brute.insert(stored.back());
    }
    std::vector<std::int64_t> expected;
    for (std::int64_t t = first; t < end; ++t)
      if (!brute.count(t)) expected.push_back(t);
    const std::int64_t block_size = 1 + static_cast<std::int64_t>(random() % 7);
    const BlockPlan plan(pending_trials(first, end, TrialRanges::of(stored)), block_size);
    std::vector<std::int64_t> planned;
    for (std::int64_t b = 0; b < plan.blocks(); ++b) {
      const std::vector<std::int64_t> block = plan.block(b);
      EXPECT_LE(static_cast<std::int64_t>(block.size()), block_size);
      planned.insert(planned.end(), block.begin(), block.end());
    }
    EXPECT_EQ(planned, expected) << round;
  }
  const BlockPlan huge(pending_trials(0, kMaxTrials, {}), 100);
  EXPECT_EQ(huge.trials().ranges().size(), 1u);
  EXPECT_EQ(huge.blocks(), kMaxTrials / 100);
  EXPECT_EQ(huge.block(kMaxTrials / 100 - 1).back(), kMaxTrials - 1);
}

TEST(BlockPlan, ShardsPartitionTheTrialsExactly) {
  for (std::int64_t trials : {1, 7, 100, 1001})
    for (std::int64_t count : {1, 2, 3, 8, 13}) {
      std::int64_t next = 0;
      for (std::int64_t i = 0; i < count; ++i) {
        const auto [first, end] = shard_range(trials, {i, count});
        EXPECT_EQ(first, next);
        EXPECT_LE(end - first, trials / count + 1);
        next = end;
      }
      EXPECT_EQ(next, trials);
    }
  EXPECT_EQ(parse_shard("2/5").index, 2);
  EXPECT_EQ(parse_shard("2/5").count, 5);
  for (const char* bad : {"5/5", "-1/3", "1/-3", "1/", "/3", "a/b", "1/3x", "13"})
    EXPECT_THROW(parse_shard(bad), InvalidSetting) << bad;
}

TEST(BlockCodec, RoundTripKeepsEveryBitNaNIncluded) {
  TrialRecord r;
  r.trial = 7;
  r.plant = "nlpv";
  r.scenario = "paper-1";
  r.result.payload = 0.1;
  r.result.l2_gain = std::numeric_limits<double>::quiet_NaN();
  EstimatorOutcome o;
  o.estimator = vocabulary::EstimatorId::Ekf;
  o.metrics.values[0] = {1.0 / 3, 2e-300, -0.0, std::numeric_limits<double>::quiet_NaN()};
  o.diverged = true;
  o.diverged_at = 0.04;
  r.result.outcomes = {o};
  vocabulary::SeriesRow row{};
  row[0] = 0.01;
  r.series = {row};
  const std::vector<TrialRecord> back = decode_block(encode_block({r}));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].trial, 7);
  EXPECT_EQ(back[0].scenario, "paper-1");
  EXPECT_TRUE(std::isnan(back[0].result.l2_gain));
  ASSERT_EQ(back[0].result.outcomes.size(), 1u);
  EXPECT_EQ(back[0].result.outcomes[0].estimator, vocabulary::EstimatorId::Ekf);
  EXPECT_EQ(std::memcmp(back[0].result.outcomes[0].metrics.values[0].data(),
                        o.metrics.values[0].data(), 3 * sizeof(double)),
            0);
  EXPECT_TRUE(std::isnan(back[0].result.outcomes[0].metrics.values[0][3]));
  EXPECT_EQ(back[0].series[0][0], 0.01);
}

}  // namespace
}  // namespace hinfmc::study
