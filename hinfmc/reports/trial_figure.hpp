#pragma once
// The time-series figure of one trial, like the paper's Figures 1–2: one panel per state,
// the true state against each estimator's estimate.
#include <cstddef>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/estimator_table.hpp"

namespace hinfmc::reports {

/// Reads `series_csv` (columns t, x1..x4, then x1..x4 of each of `estimators` in order,
/// possibly more after them) of `samples` rows and writes `stem`.svg and `stem`.png,
/// drawing at most kMaxDrawnSamples of them (every k-th), so that a long trial's figure stays
/// a few MB (a 10⁶-sample trial drew a 166 MB SVG).
inline constexpr std::size_t kMaxDrawnSamples = 4000;
void plot_trial_series(const std::string& series_csv, const std::string& stem,
                       const std::string& title,
                       const std::vector<vocabulary::EstimatorId>& estimators, std::size_t samples);

/// How the estimate at `position` is drawn ("dashed", "dotted", ...), for captions.
std::string trial_series_style(std::size_t position);

}  // namespace hinfmc::reports
