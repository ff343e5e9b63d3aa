#pragma once
// The values of a batch of trials in lock step, one per SIMD lane, as plain arrays: the
// batch kernels' interface (sim/batch.hpp) and their vector arithmetic (sim/lanes.hpp)
// both speak them.
//
// Thread safety: plain values.
#include <array>

#include "hinfmc/sim/nlpv_model.hpp"

namespace hinfmc::sim {

/// Trials per batch: 4 doubles, one AVX register (two SSE2 registers in the SSE2 build).
inline constexpr int kLaneWidth = 4;

/// One value per lane.
struct alignas(32) Lanes {
  double v[kLaneWidth];
  double& operator[](int lane) { return v[lane]; }
  double operator[](int lane) const { return v[lane]; }
  static Lanes all(double x) { return Lanes{{x, x, x, x}}; }
};
static_assert(kLaneWidth == 4, "Lanes::all lists kLaneWidth values");

/// ρ per lane over one sample interval: at its start, middle and end (RK4's stage times,
/// sim/prediction.hpp). A single Lanes is held over the interval (a measured schedule).
struct LaneSchedule {
  Lanes start, middle, end;
  LaneSchedule(const Lanes& held) : start(held), middle(held), end(held) {}  // NOLINT: implicit
  LaneSchedule(const Lanes& at_start, const Lanes& at_middle, const Lanes& at_end)
      : start(at_start), middle(at_middle), end(at_end) {}
};

/// A state per lane (row j holds x_j of every lane) and an output per lane (rows 0..p−1).
using BatchState = std::array<Lanes, kStates>;
using BatchOutput = std::array<Lanes, kMaxOutputs>;

}  // namespace hinfmc::sim
