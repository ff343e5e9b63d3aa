#pragma once
// [calibration]: the trials on which "tuned" noise and "calibrated" H∞ designs are chosen
// (model/calibration.hpp runs them; each tuned estimator's plan gives its candidates).
//
// Thread safety: plain values and pure functions.
#include <cstdint>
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

inline constexpr std::uint64_t kCalibrationFirstIndex = std::uint64_t{1} << 62;

}  // namespace hinfmc::study
