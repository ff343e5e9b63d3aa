#include "study/random_stream.hpp"

#include <cmath>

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
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  // u1 in (0, 1] so that log(u1) is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  spare_normal_ = radius * std::sin(kTwoPi * u2);
  has_spare_normal_ = true;
  return radius * std::cos(kTwoPi * u2);
}

}  // namespace hinfmc::study
