#include "hinfmc/engine/block_plan.hpp"

#include <algorithm>
#include <stdexcept>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/config/config.hpp"

namespace hinfmc::study {

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  const InvalidSetting bad("shard", text, "i/N with integers 0 <= i < N");
  Shard shard;
  try {
    std::size_t used_i = 0, used_n = 0;
    if (slash == std::string::npos || slash == 0 || text[0] == '-' || text[slash + 1] == '-')
      throw bad;
    shard.index = std::stoll(text.substr(0, slash), &used_i);
    shard.count = std::stoll(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1) throw bad;
  } catch (const std::exception&) {
    throw bad;
  }
  if (shard.count < 1 || shard.count > kMaxTrials || shard.index < 0 || shard.index >= shard.count)
    throw bad;
  return shard;
}

std::pair<std::int64_t, std::int64_t> shard_range(std::int64_t trials, const Shard& shard) {
  // i·T <= N·T <= 10⁸·10⁸ fits in 64 bits (both are capped at kMaxTrials), so ⌊iT/N⌋ is exact.
  const auto bound = [&](std::int64_t i) { return i * trials / shard.count; };
  return {bound(shard.index), bound(shard.index + 1)};
}

TrialRanges TrialRanges::of(std::vector<std::int64_t> indices) {
  std::sort(indices.begin(), indices.end());
  TrialRanges set;
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (i == 0 || indices[i] != indices[i - 1]) set.append(indices[i], indices[i] + 1);
  return set;
}

void TrialRanges::append(std::int64_t first, std::int64_t end) {
  if (end <= first) return;
  if (!ranges_.empty() && first < ranges_.back().second)
    throw std::logic_error("TrialRanges::append: ranges must be appended in ascending order");
  if (!ranges_.empty() && first == ranges_.back().second)
    ranges_.back().second = end;
  else
    ranges_.emplace_back(first, end);
  count_ += end - first;
}

bool TrialRanges::contains(std::int64_t index) const {
  const auto after =
      std::upper_bound(ranges_.begin(), ranges_.end(), index,
                       [](std::int64_t value, const std::pair<std::int64_t, std::int64_t>& r) {
                         return value < r.first;
                       });
  return after != ranges_.begin() && index < std::prev(after)->second;
}

std::vector<std::int64_t> TrialRanges::indices() const {
  std::vector<std::int64_t> all;
  for (const auto& [first, end] : ranges_)
    for (std::int64_t t = first; t < end; ++t) all.push_back(t);
  return all;
}

TrialRanges pending_trials(std::int64_t first, std::int64_t end, const TrialRanges& done) {
  TrialRanges todo;
  std::int64_t next = first;  // the first index not yet decided
  for (const auto& [done_first, done_end] : done.ranges()) {
    if (done_end <= next) continue;
    if (done_first >= end) break;
    todo.append(next, std::min(done_first, end));
    next = std::max(next, done_end);
  }
  todo.append(next, end);
  return todo;
}

BlockPlan::BlockPlan(TrialRanges trials, std::int64_t block_size)
    : trials_(std::move(trials)), block_size_(block_size) {
  if (block_size_ < 1) throw std::logic_error("BlockPlan: block_size must be >= 1");
  std::int64_t held = 0;
  for (const auto& [first, end] : trials_.ranges()) {
    before_.push_back(held);
    held += end - first;
  }
}

std::int64_t BlockPlan::blocks() const {
  return (trials_.count() + block_size_ - 1) / block_size_;
}

std::vector<std::int64_t> BlockPlan::block(std::int64_t b) const {
  const std::int64_t begin = b * block_size_;
  const std::int64_t end = std::min<std::int64_t>(begin + block_size_, trials_.count());
  std::vector<std::int64_t> indices;
  if (begin >= end) return indices;
  indices.reserve(static_cast<std::size_t>(end - begin));
  // The range holding the begin-th pending index, then onwards.
  std::size_t r = static_cast<std::size_t>(std::upper_bound(before_.begin(), before_.end(), begin) -
                                           before_.begin()) -
                  1;
  std::int64_t position = begin;
  for (; r < before_.size() && position < end; ++r) {
    const auto [first, last] = trials_.ranges()[r];
    for (std::int64_t t = first + (position - before_[r]); t < last && position < end; ++t) {
      indices.push_back(t);
      ++position;
    }
  }
  return indices;
}

}  // namespace hinfmc::study
