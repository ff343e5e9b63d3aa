#pragma once
// [calibration]: the trials on which "tuned" noise and "calibrated" H∞ designs are chosen
// (model/calibration.hpp runs them; each tuned estimator's plan gives its candidates).
//
// Thread safety: plain values and pure functions.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hinfmc::study {

/// Their trial indices start at kCalibrationFirstIndex, so their random streams never
/// coincide with a campaign's (whose indices are < kMaxTrials). The rule, for every tuned
/// estimator alike: the candidate with the smallest mean over calibration trials of
/// Σ_j mean_{t >= from} (x_j − x̂_j)²; a candidate that diverges in any calibration trial is
/// out. Ties go to the first candidate in grid order.
struct CalibrationSettings {
  std::int64_t trials = 8;
  double from = 1.0;  ///< s: the criterion skips the initial transient every estimator shares
  /// q_d grid of the tuned filters: log-spaced, `q_points` values from q_min to q_max.
  double q_min = 1e-10, q_max = 1e-2;
  int q_points = 17;
  std::vector<double> q_grid() const;
  void validate() const;  ///< InvalidSetting naming the key
};

/// The hard limits of a tuned q_d: below 1e-30 it is nothing next to the rounding of a
/// covariance of order 1, above 1e10 a state no divergence threshold lets live.
inline constexpr double kMinTunedQ = 1e-30;
inline constexpr double kMaxTunedQ = 1e10;

/// One calibrated parameter of an estimator and how its grid extends: an optimum on the
/// grid's edge means the grid decided, not the estimator, so calibration adds the value one
/// step beyond that edge and repeats until the optimum is interior, the next value would pass
/// a hard limit, or the value beyond is no candidate (diverges, or has no certified design).
struct TuningAxis {
  enum class Step {
    Log,               ///< × or ÷ the grid's outer ratio (10 for a one-point grid)
    LogDistanceToOne,  ///< a disk radius r: 1 − r halves going up, r halves going down
  };
  std::string name;                ///< the key in a candidate's settings ("q_d", "alpha", …)
  std::vector<double> values;      ///< the initial grid, ascending
  double lowest = 0, highest = 0;  ///< the hard limits, inclusive
  Step step = Step::Log;
  /// The value one step beyond `edge` (the smallest or largest value tried) going up or
  /// down, or nothing when `edge` is at the hard limit on that side.
  std::optional<double> beyond(double edge, bool up) const;
};

inline constexpr std::uint64_t kCalibrationFirstIndex = std::uint64_t{1} << 62;

}  // namespace hinfmc::study
