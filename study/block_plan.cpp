#include "study/block_plan.hpp"

#include <algorithm>
#include <stdexcept>

#include "study/config.hpp"
#include "study/errors.hpp"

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

std::vector<std::int64_t> pending_trials(std::int64_t first, std::int64_t end,
                                         const std::set<std::int64_t>& done) {
  std::vector<std::int64_t> todo;
  for (std::int64_t t = first; t < end; ++t)
    if (!done.count(t)) todo.push_back(t);
  return todo;
}

BlockPlan::BlockPlan(std::vector<std::int64_t> trials, std::int64_t block_size)
    : trials_(std::move(trials)), block_size_(block_size) {
  if (block_size_ < 1) throw std::logic_error("BlockPlan: block_size must be >= 1");
}

std::int64_t BlockPlan::blocks() const {
  return (static_cast<std::int64_t>(trials_.size()) + block_size_ - 1) / block_size_;
}

std::vector<std::int64_t> BlockPlan::block(std::int64_t b) const {
  const std::int64_t begin = b * block_size_;
  const std::int64_t end = std::min<std::int64_t>(begin + block_size_, trials_.size());
  return {trials_.begin() + begin, trials_.begin() + end};
}

}  // namespace hinfmc::study
