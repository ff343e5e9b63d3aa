#pragma once
// [calibration]: the trials on which "tuned" noise and "calibrated" H∞ designs are chosen
// (model/calibration.hpp runs them; each tuned estimator's plan gives its candidates).
//
// Thread safety: plain values and pure functions.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hinfmc/base/name_table.hpp"

namespace hinfmc::study {

/// How a candidate's errors on the states add up to its score (CalibrationSettings).
///   sum         Σ_j MSE_j: the states in their own units, so with angles only the rates'
///               larger errors decide and the angles are traded away;
///   normalized  Σ_j MSE_j / s_j² with the case's fixed scale s_j of each state: σ_v for a
///               measured state, [metrics] rate_scale for one that is not (the scales of
///               the convergence band), so each state counts by its error relative to what
///               a measurement of it (or a declared rate accuracy) already gives.
enum class CalibrationCriterion { Sum, Normalized };

inline constexpr NameTable<CalibrationCriterion, 2> kCalibrationCriterionNames{
    {{{CalibrationCriterion::Sum, "sum"}, {CalibrationCriterion::Normalized, "normalized"}}}};

/// Their trial indices start at kCalibrationFirstIndex, so their random streams never
/// coincide with a campaign's (whose indices are < kMaxTrials). The rule, for every tuned
/// estimator alike: the candidate with the smallest mean over calibration trials of
/// Σ_j w_j mean_{t >= from} (x_j − x̂_j)² (w_j = 1, or 1/s_j² for the normalized criterion);
/// a candidate that diverges in any calibration trial is out. Criteria within 0.1 % tie, and
/// the tie goes to the candidate tried first (grid order, then the search's).
struct CalibrationSettings {
  std::int64_t trials = 8;
  double from = 1.0;  ///< s: the criterion skips the initial transient every estimator shares
  CalibrationCriterion criterion = CalibrationCriterion::Normalized;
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
  /// The axis's lattice: index i in [0, n) is the grid's values[i]; past the top, index
  /// n − 1 + k is the top value times the outer ratio to the k (a disk radius: 1 − r halved k
  /// times; a top of 0: 10^(k−1)), and below the bottom likewise. Every value reached by any
  /// path is then the same double, and lattice distances are whole numbers of steps (up to the
  /// hard limits: a value clamped to one maps back to the nearest lattice index below it).
  /// The index of a lattice value (the nearest, for any other value).
  int index_of(double value) const;
  /// The value at a lattice index, clamped to [lowest, highest].
  double value_at(int index) const;
  /// The value one step beyond `edge` going up or down, or nothing when `edge` is at the
  /// hard limit on that side.
  std::optional<double> beyond(double edge, bool up) const;
  /// How many steps `value` lies beyond the initial grid on the side `up` says (0 inside).
  int steps_beyond(double value, bool up) const;
};

inline constexpr std::uint64_t kCalibrationFirstIndex = std::uint64_t{1} << 62;

}  // namespace hinfmc::study
