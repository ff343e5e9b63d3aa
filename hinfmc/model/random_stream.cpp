#include "hinfmc/model/random_stream.hpp"

namespace hinfmc::study {

RandomStream::RandomStream(std::uint64_t seed, std::uint64_t trial, Stream stream) {
  key_ = {{seed, trial}};
  counter_ = {{static_cast<std::uint64_t>(stream), 0, 0, 0}};
}

std::uint64_t RandomStream::next_u64() {
  if (used_ == 4) {
    block_ = Philox()(counter_, key_);
    ++counter_[1];
    used_ = 0;
  }
  return block_[used_++];
}

double RandomStream::uniform() {
  return static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
}

double RandomStream::normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  // u1 in (0, 1] so that log(u1) is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  double z_cos = 0;
  sim::box_muller_one(u1, u2, z_cos, spare_normal_);
  has_spare_normal_ = true;
  return z_cos;
}

namespace {

std::array<RandomStream, sim::kLaneWidth> streams_of(
    std::uint64_t seed, const std::array<std::uint64_t, sim::kLaneWidth>& trials, Stream stream) {
  static_assert(sim::kLaneWidth == 4, "streams_of lists kLaneWidth streams");
  return {RandomStream(seed, trials[0], stream), RandomStream(seed, trials[1], stream),
          RandomStream(seed, trials[2], stream), RandomStream(seed, trials[3], stream)};
}

}  // namespace

NormalLanes::NormalLanes(std::uint64_t seed,
                         const std::array<std::uint64_t, sim::kLaneWidth>& trials, Stream stream)
    : streams_(streams_of(seed, trials, stream)) {
  for (int l = 0; l < sim::kLaneWidth; ++l) {
    source_[static_cast<std::size_t>(l)] = l;
    for (int k = 0; k < l; ++k)
      if (trials[static_cast<std::size_t>(k)] == trials[static_cast<std::size_t>(l)]) {
        source_[static_cast<std::size_t>(l)] = k;
        break;
      }
  }
}

sim::Lanes NormalLanes::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  sim::Lanes u1{}, u2{}, z_cos;
  for (int l = 0; l < sim::kLaneWidth; ++l) {
    const int from = source_[static_cast<std::size_t>(l)];
    if (from != l) {  // the same stream as lane `from`: the same words
      u1[l] = u1[from];
      u2[l] = u2[from];
      continue;
    }
    RandomStream& s = streams_[static_cast<std::size_t>(l)];
    u1[l] = 1.0 - s.uniform();  // as RandomStream::normal(): u1 in (0, 1]
    u2[l] = s.uniform();
  }
  sim::box_muller(u1, u2, z_cos, spare_);
  has_spare_ = true;
  return z_cos;
}

}  // namespace hinfmc::study
