#pragma once
// [metrics]: where the steady-state window starts and how the convergence band is set
// (model/metric_accumulator.hpp computes the metrics with them).
//
// Thread safety: plain values; validate() is pure.
#include <algorithm>
#include <optional>

namespace hinfmc::study {

/// [metrics]: the steady-state window and the convergence band (README "Metrics").
struct MetricSettings {
  /// T_s, s: the steady-state window is [T_s, T]. Absent: 1 s, or T/2 for a scenario shorter
  /// than 2 s (so that short test scenarios keep a window).
  std::optional<double> steady_from;
  double convergence_band = 5.0;    ///< the band in multiples of the steady RMSE
  double convergence_floor = 1e-3;  ///< the band's absolute lower bound (state units)
  /// T_s for a scenario of duration T.
  double steady_from_for(double duration) const {
    return steady_from.value_or(std::min(1.0, 0.5 * duration));
  }
  /// InvalidSetting naming the field when a value is impossible.
  void validate() const;
};

}  // namespace hinfmc::study
