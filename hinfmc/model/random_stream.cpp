#include "hinfmc/model/random_stream.hpp"

#include "hinfmc/sim/deterministic_math.hpp"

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

namespace {

/// Gamma(a, 1) for a >= 1 by Marsaglia and Tsang (2000), "A simple method for generating
/// gamma variables": d = a − 1/3, c = 1/√(9d); draw z ~ N(0, 1) until v = (1 + cz)³ > 0 and
/// ln u < z²/2 + d − dv + d ln v for a uniform u; then dv.
double gamma_at_least_one(double a, RandomStream& stream) {
  const double d = a - 1.0 / 3.0;
  const double c = 1.0 / __builtin_sqrt(9.0 * d);
  for (;;) {
    const double z = stream.normal();
    const double base = 1.0 + c * z;
    if (base <= 0) continue;
    const double v = base * base * base;
    const double u = 1.0 - stream.uniform();  // (0, 1]: its log is finite
    if (sim::deterministic_log(u) < 0.5 * z * z + d - d * v + d * sim::deterministic_log(v))
      return d * v;
  }
}

}  // namespace

double draw_noise(NoiseClass kind, const NoiseSettings& settings, RandomStream& stream,
                  bool* outlier) {
  switch (kind) {
    case NoiseClass::Gaussian:
      return stream.normal();
    case NoiseClass::StudentT: {
      // t_ν = z / √(χ²_ν/ν) with χ²_ν = 2·Gamma(ν/2) (ν > 2, so the shape is above 1), scaled
      // by √((ν − 2)/ν) to unit variance: z·√((ν − 2)/χ²_ν).
      const double nu = settings.nu;
      const double z = stream.normal();
      const double chi_squared = 2.0 * gamma_at_least_one(nu / 2.0, stream);
      return z * __builtin_sqrt((nu - 2.0) / chi_squared);
    }
    case NoiseClass::Outliers: {
      const bool contaminated = stream.uniform() < settings.outlier_rate;
      if (outlier) *outlier = contaminated;
      const double z = stream.normal();
      return contaminated ? settings.outlier_scale * z : z;
    }
    case NoiseClass::Bounded:
      return settings.bound * (2.0 * stream.uniform() - 1.0);
  }
  return stream.normal();
}

NoiseLanes::NoiseLanes(std::uint64_t seed, const std::array<std::uint64_t, sim::kLaneWidth>& trials,
                       Stream stream, NoiseClass kind, const NoiseSettings& settings)
    : kind_(kind),
      settings_(settings),
      normal_(seed, trials, stream),
      streams_(streams_of(seed, trials, stream)) {}

sim::Lanes NoiseLanes::next() {
  if (kind_ == NoiseClass::Gaussian) return normal_.next();
  sim::Lanes xi{};
  for (int l = 0; l < sim::kLaneWidth; ++l)
    xi[l] = draw_noise(kind_, settings_, streams_[static_cast<std::size_t>(l)]);
  return xi;
}

}  // namespace hinfmc::study
