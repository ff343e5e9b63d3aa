#pragma once
// Which trial indices a run computes, cut into blocks (DESIGN.md §8–§9): a shard is a range
// of trial indices, never its own seed; a resumed run skips the indices already stored;
// block b of the plan belongs to MPI rank b mod K. Pure functions.
#include <cstdint>
#include <set>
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

/// The indices of [first, end) not in `done`, ascending.
std::vector<std::int64_t> pending_trials(std::int64_t first, std::int64_t end,
                                         const std::set<std::int64_t>& done);

/// Consecutive blocks of at most `block_size` pending indices.
class BlockPlan {
 public:
  BlockPlan(std::vector<std::int64_t> trials, std::int64_t block_size);
  std::int64_t blocks() const;
  /// The trial indices of block b, in order.
  std::vector<std::int64_t> block(std::int64_t b) const;
  /// The rank that computes block b among `ranks`.
  static int owner(std::int64_t b, int ranks) { return static_cast<int>(b % ranks); }
  const std::vector<std::int64_t>& trials() const { return trials_; }

 private:
  std::vector<std::int64_t> trials_;
  std::int64_t block_size_;
};

}  // namespace hinfmc::study
