#pragma once
// Commits blocks on a thread of its own, so the engine's threads compute block b + 1 while
// block b is written (storage is otherwise a serial share of every block).
//
// Thread safety: push(), failed() and finish() are called from one thread (the engine's);
// the sink and the `committed` callback are called only from the writer's thread, in the
// order the blocks were pushed. At most two blocks wait.
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hinfmc/model/trial_record.hpp"

namespace hinfmc::study {

/// Where the engine's results go: whole blocks, in block order, from one thread.
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  /// Stores a block; throws (std::exception) when it cannot, and the run stops.
  virtual void write_block(const std::vector<TrialRecord>& records) = 0;
};

class BlockWriter {
 public:
  /// `committed` is called after each block the sink accepted, with that block.
  BlockWriter(ResultSink& sink, std::function<void(const std::vector<TrialRecord>&)> committed);
  ~BlockWriter();
  BlockWriter(const BlockWriter&) = delete;
  BlockWriter& operator=(const BlockWriter&) = delete;

  /// Queues a block; waits while two are queued. Dropped once the sink has failed.
  void push(std::vector<TrialRecord> records);
  bool failed();
  /// Commits what is queued, stops the thread, and returns the sink's first error ("" when
  /// none).
  std::string finish();

 private:
  void loop();
  void fail(const std::string& error);

  ResultSink& sink_;
  std::function<void(const std::vector<TrialRecord>&)> committed_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<std::vector<TrialRecord>> queue_;
  bool closing_ = false;
  bool failed_ = false;
  std::string error_;  ///< the sink's message when failed_
  std::thread thread_;
};

}  // namespace hinfmc::study
