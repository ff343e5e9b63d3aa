// The figures of a sweep campaign (report_figures.hpp): robustness curves along a 1-D sweep,
// the winner and ratio maps of a 2-D sweep. Every number is read from the summary's cells
// at each point; nothing is recomputed here.
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "hinfmc/reports/figure_support.hpp"
#include "hinfmc/reports/report_figures.hpp"

namespace hinfmc::reports::detail {

namespace {

using vocabulary::CampaignSummary;
using vocabulary::SweepInfo;

/// `text` with every character outside [A-Za-z0-9.-] replaced by '_' (a file name part).
std::string file_part(const std::string& text) {
  std::string out = text;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') c = '_';
  return out;
}

std::string curve_key(const vocabulary::Case& curve) {
  return file_part(curve.plant) + "_" + file_part(curve.scenario) + "_" +
         file_part(curve.measurement);
}

std::string metric_label() {
  return headline().label;
}

std::string curve_title(const vocabulary::Case& curve) {
  return curve.plant + " plant, scenario " + curve.scenario + ", " + curve.measurement +
         " measurement";
}

/// The headline cell of one estimator and state at a point, NaN fields when absent.
statistics::Summary cell_at(const vocabulary::SummaryIndex& index, const vocabulary::Case& curve,
                            std::int64_t point, EstimatorId estimator, int state) {
  const vocabulary::GroupCell* g =
      index.group(curve.at_point(point), estimator, state, vocabulary::kHeadlineMetric);
  statistics::Summary none;
  none.mean = none.ci95 = kNaN;
  return g ? g->stats : none;
}

std::string infeasible_note(const SweepInfo& sweep, std::size_t axis) {
  std::string list;
  for (const vocabulary::SweepPoint& p : sweep.points)
    if (!p.infeasible.empty()) list += (list.empty() ? "" : ", ") + compact(p.values[axis]);
  return list.empty() ? ""
                      : " No certified H∞ design exists at " + sweep.axes[axis].key + " = " + list +
                            ": the trials there are stored as failed, and no estimator "
                            "is drawn at those points.";
}

/// A 1-D sweep's robustness curves of one case: the headline metric's mean ± 95 % CI against
/// the swept value, one curve per estimator, one panel per state; crossovers dashed.
FigureFile curve_figure(const CampaignSummary& summary, const vocabulary::SummaryIndex& index,
                        const vocabulary::Case& curve, const std::string& fig_dir) {
  const SweepInfo& sweep = summary.sweep;
  const std::vector<EstimatorId>& estimators = summary.campaign.estimators;
  const vocabulary::SweepAxis& axis = sweep.axes.front();
  const bool log_x = axis.scale == "log";
  const std::string stem = "sweep_" + curve_key(curve);
  DataFile data(fig_dir + "/" + stem + ".dat");
  std::ostringstream s;
  s << kScriptHead << "set multiplot layout 2,2 margins 0.08,0.98,0.14,0.92 spacing 0.08,0.12 "
    << "title "
    << reports::gnuplot_string(
           literal(metric_label() + " vs " + axis.key + ", " + curve_title(curve)))
    << "\nset xlabel " << reports::gnuplot_string(literal(axis.key)) << "\nset ylabel "
    << reports::gnuplot_string(literal(metric_label())) << "\nset pointsize 0.9\n"
    << (log_x ? "set logscale x\n" : "unset logscale x\n")
    << "set key at screen 0.5, screen 0.01 center bottom horizontal maxrows 1 font ',11'\n";
  Range x;
  for (const vocabulary::SweepPoint& p : sweep.points) x.add(p.values[0]);
  s << "set xrange " << x.padded(log_x) << "\n";
  std::size_t crossings_drawn = 0;
  bool key_drawn = false;
  for (int state = 1; state <= 4; ++state) {
    Range y;
    std::vector<std::vector<statistics::Summary>> cells(estimators.size());
    for (std::size_t e = 0; e < estimators.size(); ++e)
      for (const vocabulary::SweepPoint& p : sweep.points) {
        cells[e].push_back(cell_at(index, curve, p.index, estimators[e], state));
        const statistics::Summary& st = cells[e].back();
        y.add(st.mean);
        if (std::isfinite(st.mean) && std::isfinite(st.ci95)) y.add(st.mean + st.ci95);
      }
    // On a log axis a CI reaching zero or below is drawn down to the panel's floor.
    const double floor = y.wants_log() ? y.lo / std::pow(y.hi / y.lo, 0.05) : -kInf;
    std::vector<std::string> clauses;
    for (std::size_t e = 0; e < estimators.size(); ++e) {
      std::vector<std::vector<double>> rows;
      for (std::size_t i = 0; i < sweep.points.size(); ++i) {
        const statistics::Summary& st = cells[e][i];
        if (!std::isfinite(st.mean)) continue;
        const double ci = std::isfinite(st.ci95) ? st.ci95 : 0.0;
        rows.push_back(
            {sweep.points[i].values[0], st.mean, std::max(st.mean - ci, floor), st.mean + ci});
      }
      const EstimatorId id = estimators[e];
      const int block = data.add(
          std::string(info(id).name) + " x" + std::to_string(state) + " value mean ci_low ci_high",
          rows);
      if (block >= 0)
        clauses.push_back(data.source(block) +
                          " using 1:2:3:4 with yerrorlines pt 7 lw 2 lc rgb '" + info(id).colour +
                          "' title " + reports::gnuplot_string(info(id).label));
    }
    s << "set title 'x_" << state << "'\nunset arrow\n";
    for (const vocabulary::Crossover& c : sweep.crossovers)
      if (c.where == curve && c.state == state) {
        s << "set arrow from " << num(c.at) << ", graph 0 to " << num(c.at)
          << ", graph 1 nohead dt 2 lc rgb '#555555'\n";
        ++crossings_drawn;
      }
    if (clauses.empty()) {
      s << empty_panel("no finite " + metric_label());
      continue;
    }
    s << y.y_axis() << "plot " << join(clauses) << "\n";
    if (!key_drawn) s << "unset key\n";
    key_drawn = true;
  }
  s << "unset multiplot\n";
  data.write();
  plot(s.str(), fig_dir + "/" + stem, 1100, 760);
  return {stem, metric_label() + " vs " + axis.key + ", " + curve_title(curve),
          metric_label() + " of every estimator (" + colour_legend(estimators) + ") against " +
              axis.key + (log_x ? " (log axis)" : "") + ", " + curve_title(curve) +
              ": the mean over the point's trials with its 95 % confidence interval, one panel "
              "per state. Every point runs the same trial indices with the same random streams. " +
              (crossings_drawn ? "Dashed lines: crossovers, where a compared pair's mean paired "
                                 "difference changes sign (see the crossover table). "
                               : "") +
              "Diverged runs are left out of the means." + infeasible_note(sweep, 0),
          kSummaryFigure};
}

/// A 2-D sweep's map of one case: per state, the grid of points coloured by the estimator
/// with the lowest mean (winner = true), or by log10 of the first estimator's mean over the
/// best other estimator's mean (winner = false); every cell is labelled.
FigureFile map_figure(const CampaignSummary& summary, const vocabulary::SummaryIndex& index,
                      const vocabulary::Case& curve, const std::string& fig_dir, bool winner) {
  const SweepInfo& sweep = summary.sweep;
  const std::vector<EstimatorId>& estimators = summary.campaign.estimators;
  const std::string stem = std::string(winner ? "winner_" : "ratio_") + curve_key(curve);
  DataFile data(fig_dir + "/" + stem + ".dat");
  const std::size_t nx = static_cast<std::size_t>(std::count_if(
      sweep.points.begin(), sweep.points.end(),
      [&](const vocabulary::SweepPoint& p) { return p.values[1] == sweep.points[0].values[1]; }));
  const std::size_t ny = sweep.points.size() / std::max<std::size_t>(1, nx);
  // Points are x-major (point = i_x · n_y + i_y).
  auto tics = [&](std::size_t axis) {
    std::string t;
    const std::size_t n = axis == 0 ? nx : ny;
    for (std::size_t i = 0; i < n; ++i) {
      const vocabulary::SweepPoint& p = sweep.points[axis == 0 ? i * ny : i];
      t += (i ? ", " : "") + reports::gnuplot_string(compact(p.values[axis])) + " " +
           std::to_string(i);
    }
    return "(" + t + ")";
  };
  std::ostringstream s;
  const std::string first = info(estimators.front()).label;
  s << kScriptHead << "set multiplot layout 2,2 margins 0.09,0.93,0.1,0.9 spacing 0.16,0.14 title "
    << reports::gnuplot_string(literal(
           std::string(winner ? "Lowest " : "Ratio of ") +
           (winner ? metric_label() : first + " to the best other estimator, " + metric_label()) +
           ", " + curve_title(curve)))
    << "\nset xlabel " << reports::gnuplot_string(literal(sweep.axes[0].key)) << "\nset ylabel "
    << reports::gnuplot_string(literal(sweep.axes[1].key)) << "\nset xtics " << tics(0)
    << "\nset ytics " << tics(1) << "\nset xrange [-0.5:" << nx - 0.5
    << "]\nset yrange [-0.5:" << ny - 0.5 << "]\nunset key\nset tics font ',8'\n";
  if (winner) {
    s << "set cbrange [-0.5:" << estimators.size() - 0.5 << "]\nset palette maxcolors "
      << estimators.size() << " defined (";
    for (std::size_t e = 0; e < estimators.size(); ++e)
      s << (e ? ", " : "") << e << " '" << info(estimators[e]).colour << "'";
    s << ")\nunset colorbox\n";
  } else {
    // The colour is log10 of the ratio (blue: the first estimator better), its tics the ratio.
    s << "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\nset cbrange [-1:1]\n"
      << "set cbtics ('0.1' -1, '0.3' -0.5229, '1' 0, '3' 0.4771, '10' 1) font ',8'\n";
  }
  for (int state = 1; state <= 4; ++state) {
    std::vector<std::vector<double>> cells;
    std::string labels;
    int label_count = 0;
    for (const vocabulary::SweepPoint& p : sweep.points) {
      const double ix = static_cast<double>(static_cast<std::size_t>(p.index) / ny);
      const double iy = static_cast<double>(static_cast<std::size_t>(p.index) % ny);
      std::size_t best = estimators.size();
      double best_mean = kInf, best_other = kInf;
      for (std::size_t e = 0; e < estimators.size(); ++e) {
        const double m = cell_at(index, curve, p.index, estimators[e], state).mean;
        if (!std::isfinite(m)) continue;
        if (m < best_mean) {
          best_mean = m;
          best = e;
        }
        if (e > 0) best_other = std::min(best_other, m);
      }
      const double first_mean = cell_at(index, curve, p.index, estimators.front(), state).mean;
      double value = kNaN;
      std::string label = p.infeasible.empty() ? "n/a" : "infeasible";
      if (winner && best < estimators.size()) {
        value = static_cast<double>(best);
        label = info(estimators[best]).name;
      } else if (!winner && std::isfinite(first_mean) && first_mean > 0 &&
                 std::isfinite(best_other) && best_other > 0) {
        value = std::clamp(std::log10(first_mean / best_other), -1.0, 1.0);
        label = significant(first_mean / best_other, 3);
      }
      cells.push_back({ix, iy, value});
      labels += "set label " + std::to_string(++label_count) + " " +
                reports::gnuplot_string(label) + " at " + num(ix) + ", " + num(iy) +
                " center front font ',8'\n";
    }
    // Labels are numbered per panel and cleared before the next.
    const int block = data.add(std::string(winner ? "winner" : "log10_ratio") + " x" +
                                   std::to_string(state) + " i_x i_y value",
                               cells);
    s << "set title 'x_" << state << "'\nunset label\n" << labels;
    if (block < 0) {
      s << empty_panel("no values");
      continue;
    }
    s << "plot " << data.source(block) << " using 1:2:3 with image\n";
  }
  s << "unset multiplot\n";
  data.write();
  plot(s.str(), fig_dir + "/" + stem, 1100, 900);
  const std::string what = winner ? "the estimator with the lowest mean " + metric_label() +
                                        " at each point (" + colour_legend(estimators) + ")"
                                  : "the ratio of " + first + "'s mean " + metric_label() +
                                        " to the best other estimator's (blue: " + first +
                                        " better; red: worse; "
                                        "colour clipped at a factor 10)";
  return {stem, std::string(winner ? "Winner map, " : "Ratio map, ") + curve_title(curve),
          "Per state, " + what + " over the grid of " + sweep.axes[0].key + " × " +
              sweep.axes[1].key + ", " + curve_title(curve) +
              ". Means only: the paired tests of each point are in summary.json." +
              infeasible_note(sweep, 0),
          kSummaryFigure};
}

}  // namespace

std::vector<std::function<FigureFile()>> sweep_figure_jobs(const CampaignSummary& summary,
                                                           const std::string& fig_dir) {
  std::vector<std::function<FigureFile()>> jobs;
  // One index for every job (built here, before the jobs' threads start; read-only after).
  const auto index = std::make_shared<const vocabulary::SummaryIndex>(summary);
  for (const vocabulary::Case& curve : summary.sweep_curves()) {
    if (summary.sweep.axes.size() == 1) {
      jobs.push_back([&summary, index, curve, &fig_dir] {
        return curve_figure(summary, *index, curve, fig_dir);
      });
    } else {
      for (const bool winner : {true, false})
        jobs.push_back([&summary, index, curve, &fig_dir, winner] {
          return map_figure(summary, *index, curve, fig_dir, winner);
        });
    }
  }
  return jobs;
}

}  // namespace hinfmc::reports::detail
