#include "reports/trial_figure.hpp"

#include <sstream>

#include "reports/gnuplot.hpp"

namespace hinfmc::reports {

void plot_trial_series(const std::string& series_csv, const std::string& stem,
                       const std::string& title) {
  static const char* const kLabels[4] = {"{/Symbol q}_1 (rad)", "d{/Symbol q}_1/dt (rad/s)",
                                         "{/Symbol q}_2 (rad)", "d{/Symbol q}_2/dt (rad/s)"};
  std::ostringstream script;
  script << "set datafile separator ','\n"
         << "set key autotitle columnhead\n"
         << "set multiplot layout 4,1 title " << quoted(title) << "\n"
         << "set grid\nset key top right horizontal\n";
  for (int j = 0; j < 4; ++j) {
    // Columns: 1 = t, 2..5 = x, 6..9 = H∞, 10..13 = EKF.
    script << "set ylabel " << quoted(kLabels[j]) << "\n"
           << (j == 3 ? "set xlabel 't (s)'\n" : "unset xlabel\n") << "plot " << quoted(series_csv)
           << " using 1:" << 2 + j << " with lines lw 2 lc rgb '#1f4e9c' title 'x_" << j + 1
           << "', '' using 1:" << 6 + j
           << " with lines lw 1.5 dt 2 lc rgb '#c0392b' title 'H_{/Symbol \\245}', '' using 1:"
           << 10 + j << " with lines lw 1.5 dt 3 lc rgb '#27ae60' title 'EKF'\n";
  }
  script << "unset multiplot\n";
  plot(script.str(), stem, 900, 1100);
}

}  // namespace hinfmc::reports
