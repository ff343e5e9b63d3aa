#pragma once
// Internal to reports/: the figures of the campaign report, all of the headline metric M
// (vocabulary::kHeadlineMetric) and of every estimator the campaign ran. Each figure is
// drawn by gnuplot (reports::plot) from a data file written next to it, so a reader can
// replot it:
//
//   fig/summary_<measurement>.{dat,svg,png}  the findings' figure: per measurement
//                                           configuration, M mean ± 95 % CI per state and
//                                           estimator, one panel per plant × scenario
//   fig/box_<M>_<key>.{dat,svg,png}         M per state and estimator, box plots (1×4 panels)
//   fig/hist_diff_<a>-<b>_<key>.{dat,svg,png}  per comparison a vs b: histogram of the paired
//                                           difference M(a) − M(b) per state (2×2 panels)
//   fig/robust_payload_<key>.{dat,svg,png}  M vs sampled payload mass: scatter and the
//                                           median in 10 equal-width bins (2×2 panels)
//   fig/robust_delta_a_<key>.{dat,svg,png}  the same against ‖ΔA‖
//   fig/convergence_<key>.{dat,svg,png}     running Monte Carlo mean of M with its 95 % CI
//                                           as trials accumulate in trial order (4 × estimators)
//   fig/series_<key>.{csv,svg,png}          the representative trial (true state and every
//                                           estimate), only for a case with a stored series
//
// <key> is Case::key. Metric values that are NaN (diverged) are skipped everywhere.
//
// A sweep campaign draws instead, per plant × scenario × measurement (<curve> joins them):
//   fig/sweep_<curve>.{dat,svg,png}   1-D sweep: M mean ± 95 % CI against the swept value,
//                                     one curve per estimator, a panel per state, crossovers
//   fig/winner_<curve>, fig/ratio_<curve>  2-D sweep: per state, the grid coloured by the
//                                     estimator with the lowest mean M, and by the ratio of
//                                     the first estimator's mean M to the best other's
//
// Thread safety: draw_figures() writes only under `fig_dir` and runs its gnuplot processes
// from a few worker threads of its own, joined before it returns; concurrent calls need
// distinct directories.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "hinfmc/reports/report_tables.hpp"
#include "hinfmc/reports/text_file.hpp"

namespace hinfmc::reports::detail {

struct FigureFile {
  std::string stem;            ///< file name without extension, inside fig/
  std::string alt;             ///< short description for alt text
  std::string caption;         ///< what the figure shows, with the counts it was drawn from
  std::size_t case_index = 0;  ///< kSummaryFigure for a findings figure (every case)
  /// Size in pixels, read back from the SVG's viewBox (0 when absent), so a page can
  /// reserve the figure's aspect ratio before it loads.
  int width = 0, height = 0;
};

inline constexpr std::size_t kSummaryFigure = static_cast<std::size_t>(-1);

/// Draws every figure of the cases into `fig_dir` (which must exist) and returns them in
/// report order: the summary figures (one per measurement configuration) first. Throws
/// std::runtime_error when a file cannot be written or gnuplot fails.
std::vector<FigureFile> draw_figures(const ReportInput& input, const std::vector<Case>& cases,
                                     const std::string& fig_dir);

/// The figure jobs of a sweep campaign (drawn by draw_figures in place of the per-case ones).
std::vector<std::function<FigureFile()>> sweep_figure_jobs(
    const vocabulary::CampaignSummary& summary, const std::string& fig_dir);

/// The number of equal-width bins of the metric-vs-uncertainty figures.
inline constexpr int kRobustnessBins = 10;

/// The most points a per-trial curve or scatter draws per estimator and state. Past it,
/// every k-th trial (in trial order; drawn_stride()) and the last are drawn, and what the
/// figure computes (the binned medians, the running mean's last value) still uses every
/// trial: at 2000 trials (the figures' bound) a scatter's SVG held 1.7 MB, and a
/// 1000-pixel-wide figure cannot show more points apart anyway.
inline constexpr std::size_t kMaxDrawnTrials = 1000;
/// k for n points: 1 up to kMaxDrawnTrials, else k = ⌈n / (kMaxDrawnTrials − 1)⌉, so that
/// the ⌈n/k⌉ grid rows and the last stay within kMaxDrawnTrials.
inline std::size_t drawn_stride(std::size_t n) {
  return n <= kMaxDrawnTrials ? 1 : (n + kMaxDrawnTrials - 2) / (kMaxDrawnTrials - 1);
}
/// Rows 0, k, 2k, … and the last (a thinned curve ends where the data does).
std::vector<std::vector<double>> every_kth(const std::vector<std::vector<double>>& rows,
                                           std::size_t k);

}  // namespace hinfmc::reports::detail
