#pragma once
// Internal to reports/: the figures of the campaign report. Each figure is drawn by gnuplot
// (reports::plot) from a data file written next to it, so a reader can replot it:
//
//   fig/box_rmse_<key>.{dat,svg,png}        RMSE per state, H∞ vs EKF box plots (1×4 panels)
//   fig/hist_diff_<key>.{dat,svg,png}       histogram of the paired RMSE difference H∞ − EKF
//                                           per state (2×2 panels)
//   fig/robust_payload_<key>.{dat,svg,png}  RMSE vs sampled payload mass: scatter and the
//                                           median in 10 equal-width bins (2×2 panels)
//   fig/robust_delta_a_<key>.{dat,svg,png}  the same against ‖ΔA‖
//   fig/convergence_<key>.{dat,svg,png}     running Monte Carlo mean of RMSE with its 95 % CI
//                                           as trials accumulate in trial order (2×2 panels)
//   fig/series_<key>.{csv,svg,png}          the representative trial (true vs H∞ vs EKF),
//                                           only for a case with a stored series
//
// <key> is Case::key. Metric values that are NaN (diverged) are skipped everywhere.
//
// Thread safety: draw_figures() writes only under `fig_dir` and runs its gnuplot processes
// from a few worker threads of its own, joined before it returns; concurrent calls need
// distinct directories.
#include <cstddef>
#include <string>
#include <vector>

#include "reports/report_tables.hpp"

namespace hinfmc::reports::detail {

struct FigureFile {
  std::string stem;     ///< file name without extension, inside fig/
  std::string alt;      ///< short description for alt text
  std::string caption;  ///< what the figure shows, with the counts it was drawn from
  std::size_t case_index = 0;
  /// Size in pixels, read back from the SVG's viewBox (0 when absent), so a page can
  /// reserve the figure's aspect ratio before it loads.
  int width = 0, height = 0;
};

/// Draws every figure of the cases into `fig_dir` (which must exist) and returns them in
/// report order. Throws std::runtime_error when a file cannot be written or gnuplot fails.
std::vector<FigureFile> draw_figures(const ReportInput& input, const std::vector<Case>& cases,
                                     const std::string& fig_dir);

/// Writes `text` to `path` (truncating). Throws std::runtime_error naming the path.
void write_text(const std::string& path, const std::string& text);

/// The number of equal-width bins of the RMSE-vs-uncertainty figures.
inline constexpr int kRobustnessBins = 10;

}  // namespace hinfmc::reports::detail
