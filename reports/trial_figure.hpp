#pragma once
// The time-series figure of one trial, like the paper's Figures 1–2: one panel per state,
// the true state against the H∞ and EKF estimates.
#include <string>

namespace hinfmc::reports {

/// Reads `series_csv` (header t,x1..x4,hinf_x1..hinf_x4,ekf_x1..ekf_x4,...) and writes
/// `stem`.svg and `stem`.png.
void plot_trial_series(const std::string& series_csv, const std::string& stem,
                       const std::string& title);

}  // namespace hinfmc::reports
