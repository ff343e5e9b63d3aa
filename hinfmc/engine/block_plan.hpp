#pragma once
// Which trial indices a run computes, cut into blocks (DESIGN.md §8–§9): a shard is a range
// of trial indices, never its own seed; a resumed run skips the indices already stored;
// block b of the plan belongs to MPI rank b mod K. Pure functions.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hinfmc::study {

struct Shard {
  std::int64_t index = 0;  ///< i in --shard i/N, 0-based
  std::int64_t count = 1;  ///< N
};
/// Parses "i/N" (0 <= i < N <= kMaxTrials); InvalidSetting ("shard") otherwise.
Shard parse_shard(const std::string& text);

/// Trial-index range [first, end) of a shard of a campaign of `trials` trials:
/// [⌊iT/N⌋, ⌊(i+1)T/N⌋).
std::pair<std::int64_t, std::int64_t> shard_range(std::int64_t trials, const Shard& shard);

/// A set of trial indices as ascending, disjoint, non-touching half-open ranges [first, end):
/// what a resumed run has done and what is left cost memory per gap, not per trial
/// (10⁸ pending trials are one range).
class TrialRanges {
 public:
  TrialRanges() = default;
  /// Every index in `indices` (any order, duplicates allowed).
  static TrialRanges of(std::vector<std::int64_t> indices);
  /// Adds [first, end); `first` must be >= every index already held (ascending appends).
  void append(std::int64_t first, std::int64_t end);
  std::int64_t count() const { return count_; }
  bool empty() const { return count_ == 0; }
  bool contains(std::int64_t index) const;
  const std::vector<std::pair<std::int64_t, std::int64_t>>& ranges() const { return ranges_; }
  /// Every index, ascending (for tests and small sets).
  std::vector<std::int64_t> indices() const;
  bool operator==(const TrialRanges& other) const { return ranges_ == other.ranges_; }

 private:
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges_;
  std::int64_t count_ = 0;
};

/// The indices of [first, end) not in `done`.
TrialRanges pending_trials(std::int64_t first, std::int64_t end, const TrialRanges& done);

/// Consecutive blocks of at most `block_size` pending indices.
class BlockPlan {
 public:
  BlockPlan(TrialRanges trials, std::int64_t block_size);
  std::int64_t blocks() const;
  /// The trial indices of block b, in order.
  std::vector<std::int64_t> block(std::int64_t b) const;
  /// The rank that computes block b among `ranks`.
  static int owner(std::int64_t b, int ranks) { return static_cast<int>(b % ranks); }
  const TrialRanges& trials() const { return trials_; }

 private:
  TrialRanges trials_;
  std::vector<std::int64_t> before_;  ///< indices held by the ranges before range r
  std::int64_t block_size_;
};

}  // namespace hinfmc::study
