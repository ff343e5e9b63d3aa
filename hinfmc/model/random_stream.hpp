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

}  // namespace hinfmc::study
