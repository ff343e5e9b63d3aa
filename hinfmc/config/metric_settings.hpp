#pragma once
// [metrics]: where the steady-state window starts and how the convergence band is set
// (model/metric_accumulator.hpp computes the metrics with them).
//
// Thread safety: plain values; validate() is pure.
#include <algorithm>
#include <optional>

namespace hinfmc::study {

/// [metrics]: the steady-state window and the convergence band (README "Metrics").
/// The band is fixed per case and state, the same for every estimator:
///   band_j = max(convergence_band · scale_j, convergence_floor),
///   scale_j = σ_v for a measured state, rate_scale for one that is not measured.
struct MetricSettings {
  /// T_s, s: the steady-state window is [T_s, T]. Absent: 1 s, or T/2 for a scenario shorter
  /// than 2 s (so that short test scenarios keep a window).
  std::optional<double> steady_from;
  double convergence_band = 5.0;    ///< the band in multiples of the state's scale
  double convergence_floor = 1e-3;  ///< the band's absolute lower bound (state units)
  double rate_scale = 0.05;         ///< the scale of a state that is not measured (rad/s)
  /// s: an exit from the band that begins in the last `convergence_dwell` of the horizon
  /// cannot be told from a spike and is not judged (one outlier at T is not "never").
  double convergence_dwell = 0.1;
  /// δ: the practical-significance margin of every verdict, relative. A paired ratio of
  /// steady RMSE whose 95 % CI lies inside [1/(1 + δ), 1 + δ] is "equivalent"; "better" needs
  /// it entirely beyond the margin (statistics::margin_verdict).
  double margin = 0.05;
  /// T_s for a scenario of duration T.
  double steady_from_for(double duration) const {
    return steady_from.value_or(std::min(1.0, 0.5 * duration));
  }
  /// InvalidSetting naming the field when a value is impossible.
  void validate() const;
};

}  // namespace hinfmc::study
