#include "hinfmc/engine/block_writer.hpp"

namespace hinfmc::study {

BlockWriter::BlockWriter(ResultSink& sink,
                         std::function<void(const std::vector<TrialRecord>&)> committed)
    : sink_(sink), committed_(std::move(committed)), thread_([this] { loop(); }) {}

BlockWriter::~BlockWriter() {
  if (thread_.joinable()) finish();
}

void BlockWriter::push(std::vector<TrialRecord> records) {
  std::unique_lock<std::mutex> lock(mutex_);
  space_.wait(lock, [this] { return queue_.size() < 2 || failed_; });
  if (failed_) return;
  queue_.push_back(std::move(records));
  ready_.notify_one();
}

bool BlockWriter::failed() {
  std::lock_guard<std::mutex> lock(mutex_);
  return failed_;
}

void BlockWriter::fail(const std::string& error) {
  std::lock_guard<std::mutex> lock(mutex_);
  failed_ = true;
  error_ = error.empty() ? "the sink failed without a message" : error;
  queue_.clear();
  space_.notify_all();
}

std::string BlockWriter::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  ready_.notify_one();
  thread_.join();
  return error_;
}

void BlockWriter::loop() {
  for (;;) {
    std::vector<TrialRecord> records;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready_.wait(lock, [this] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return;
      records = std::move(queue_.front());
      queue_.pop_front();
    }
    try {
      sink_.write_block(records);
      if (committed_) committed_(records);
    } catch (const std::exception& error) {
      fail(error.what());
      return;
    } catch (...) {
      fail("an exception that is not a std::exception");
      return;
    }
    space_.notify_all();
  }
}

}  // namespace hinfmc::study
