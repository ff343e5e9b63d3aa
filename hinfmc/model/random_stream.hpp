#pragma once
// Reproducible randomness (DESIGN.md §8). Every random draw of a trial comes from a stream
// that is a pure function of (campaign seed, trial index, stream id): Random123's
// Philox4x64-10 counter-based generator keyed by (seed, trial index), with the counter
// (stream id, block number, 0, 0). No state is shared between trials or threads, so any
// trial replays bit for bit from its three numbers, in any order, on any thread or rank.
//
// Uniforms use the top 53 bits of each 64-bit word; normals use the Box–Muller transform
// of sim/batch.hpp (std::normal_distribution differs between standard libraries), with
// SLEEF's deterministic log and sincos. Bit-identical results across machines therefore
// rest on Philox (exact integer arithmetic), IEEE-754 sqrt (exact) and SLEEF's cinz
// functions (the same bits from its scalar, SSE2 and AVX code), and a batch of streams
// (NormalLanes) draws exactly the numbers each stream draws alone.
#include <Random123/philox.h>

#include <array>
#include <cstdint>

#include "hinfmc/config/plant_settings.hpp"
#include "hinfmc/sim/batch.hpp"

namespace hinfmc::study {

/// The stream ids of a trial; each kind of draw has its own, so adding draws of one kind
/// never shifts another (a new ΔA model does not change the noise sequence).
enum class Stream : std::uint64_t {
  Payload = 1,
  DeltaA = 2,
  ProcessNoise = 3,
  MeasurementNoise = 4,
  LinkPerturbation = 5,
};

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t trial, Stream stream);

  /// Next raw 64-bit word.
  std::uint64_t next_u64();
  /// Uniform on [0, 1), 53-bit resolution.
  double uniform();
  /// Uniform on [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal N(0, 1) by Box–Muller (both outputs of a pair are used).
  double normal();

 private:
  using Philox = r123::Philox4x64;
  Philox::key_type key_;
  Philox::ctr_type counter_;
  Philox::ctr_type block_;
  int used_ = 4;  // words of block_ already consumed
  bool has_spare_normal_ = false;
  double spare_normal_ = 0;
};

/// kLaneWidth streams drawing normals in lock step, Box–Muller vectorized: lane l gives
/// exactly the sequence RandomStream(seed, trials[l], stream).normal() gives (tested).
class NormalLanes {
 public:
  NormalLanes(std::uint64_t seed, const std::array<std::uint64_t, sim::kLaneWidth>& trials,
              Stream stream);
  /// The next standard normal of every lane.
  sim::Lanes next();

 private:
  std::array<RandomStream, sim::kLaneWidth> streams_;
  /// The first lane with the same trial: a repeated trial (a lone trial's lanes, a short
  /// batch's padding) draws its words once.
  std::array<int, sim::kLaneWidth> source_{};
  bool has_spare_ = false;
  sim::Lanes spare_{};
};

/// One unit draw ξ of a noise class (config/plant_settings.hpp: a noise sample is σ·ξ) from
/// `stream`: gaussian one normal(); student-t a normal over √(χ²_ν/ν), the χ² by
/// Marsaglia–Tsang's gamma sampler; outliers a uniform (is it an outlier?) then a normal;
/// bounded one uniform. Every operation is exact or SLEEF's, so the draws replay bit for bit
/// on every machine. `outlier`, when given, says whether an outliers draw was contaminated.
double draw_noise(NoiseClass kind, const NoiseSettings& settings, RandomStream& stream,
                  bool* outlier = nullptr);

/// kLaneWidth streams drawing one noise class in lock step: lane l gives exactly the sequence
/// draw_noise(kind, settings, RandomStream(seed, trials[l], stream)) gives. Gaussian draws
/// are NormalLanes' (vectorized); the other classes draw lane by lane.
class NoiseLanes {
 public:
  NoiseLanes(std::uint64_t seed, const std::array<std::uint64_t, sim::kLaneWidth>& trials,
             Stream stream, NoiseClass kind, const NoiseSettings& settings);
  /// The next unit draw ξ of every lane.
  sim::Lanes next();

 private:
  NoiseClass kind_;
  NoiseSettings settings_;
  NormalLanes normal_;
  std::array<RandomStream, sim::kLaneWidth> streams_;
};

}  // namespace hinfmc::study
