#include "hinfmc/reports/trial_figure.hpp"

#include <algorithm>
#include <sstream>

#include "hinfmc/reports/gnuplot.hpp"

namespace hinfmc::reports {

namespace {

/// gnuplot dash types and their names, cycled over the estimators.
const int kDashTypes[] = {2, 3, 4, 5};
const char* const kDashNames[] = {"dashed", "dotted", "dash-dotted", "dash-dot-dotted"};

}  // namespace

std::string trial_series_style(std::size_t position) {
  return kDashNames[position % 4];
}

void plot_trial_series(const std::string& series_csv, const std::string& stem,
                       const std::string& title,
                       const std::vector<vocabulary::EstimatorId>& estimators,
                       std::size_t samples) {
  // UTF-8 throughout: the Symbol font's bytes are not UTF-8, and an SVG holding them is not
  // well-formed XML, so browsers show nothing.
  static const char* const kLabels[4] = {"θ_1 (rad)", "dθ_1/dt (rad/s)", "θ_2 (rad)",
                                         "dθ_2/dt (rad/s)"};
  const std::size_t stride =
      std::max<std::size_t>(1, (samples + kMaxDrawnSamples - 1) / kMaxDrawnSamples);
  const std::string every = stride > 1 ? " every " + std::to_string(stride) : std::string();
  std::ostringstream script;
  script << "set encoding utf8\nset datafile separator ','\n"
         << "set key autotitle columnhead\n"
         << "set multiplot layout 4,1 title " << gnuplot_string(title) << "\n"
         << "set grid\nset key top right horizontal\n";
  for (int j = 0; j < 4; ++j) {
    // Columns: 1 = t, 2..5 = x, then four per estimator in the order given.
    script << "set ylabel " << gnuplot_string(kLabels[j]) << "\n"
           << (j == 3 ? "set xlabel 't (s)'\n" : "unset xlabel\n") << "plot "
           << gnuplot_path(series_csv) << every << " using 1:" << 2 + j
           << " with lines lw 2 lc rgb '#1f4e9c' title 'x_" << j + 1 << "'";
    for (std::size_t e = 0; e < estimators.size(); ++e) {
      const vocabulary::EstimatorInfo& estimator = vocabulary::info(estimators[e]);
      script << ", ''" << every << " using 1:" << 6 + 4 * e + static_cast<std::size_t>(j)
             << " with lines lw 1.5 dt " << kDashTypes[e % 4] << " lc rgb '" << estimator.colour
             << "' title " << gnuplot_string(estimator.gnuplot);
    }
    script << "\n";
  }
  script << "unset multiplot\n";
  plot(script.str(), stem, 900, 1100);
}

}  // namespace hinfmc::reports
