#include "hinfmc/reports/report_figures.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hinfmc/reports/figure_support.hpp"
#include "hinfmc/reports/gnuplot.hpp"
#include "hinfmc/reports/trial_figure.hpp"
#include "hinfmc/statistics/statistics.hpp"

namespace hinfmc::reports::detail {

std::vector<std::vector<double>> every_kth(const std::vector<std::vector<double>>& rows,
                                           std::size_t k) {
  if (k <= 1 || rows.empty()) return rows;
  std::vector<std::vector<double>> kept;
  for (std::size_t i = 0; i < rows.size(); i += k) kept.push_back(rows[i]);
  if ((rows.size() - 1) % k != 0) kept.push_back(rows.back());
  return kept;
}

namespace {

/// The headline metric of one trial of a case, indexed [estimator position][state − 1]
/// (positions as in the campaign's estimator list); NaN where not stored or diverged.
struct TrialValues {
  long long trial = 0;
  double payload = kNaN, delta_a_norm = kNaN;
  std::vector<std::array<double, 4>> value;
};

/// What every figure of one case draws from: the estimators and each trial's values.
struct CaseData {
  std::vector<EstimatorId> estimators;
  std::vector<TrialValues> trials;
};

CaseData case_data(const std::vector<vocabulary::TrialRow>& rows, const Case& c,
                   const std::vector<EstimatorId>& estimators) {
  CaseData data{estimators, {}};
  std::map<long long, TrialValues> by_trial;  // ordered: the convergence figure needs trial order
  for (const vocabulary::TrialRow& row : rows) {
    if (!c.holds(row) || row.state < 1 || row.state > 4 || !row.estimator) continue;
    const auto at = std::find(estimators.begin(), estimators.end(), *row.estimator);
    if (at == estimators.end()) continue;
    auto [it, inserted] = by_trial.try_emplace(row.trial);
    TrialValues& t = it->second;
    if (inserted) {
      t.trial = row.trial;
      std::array<double, 4> none;
      none.fill(kNaN);
      t.value.assign(estimators.size(), none);
    }
    t.payload = row.payload;
    t.delta_a_norm = row.delta_a_norm;
    t.value[static_cast<std::size_t>(at - estimators.begin())][row.state - 1] =
        row.value(vocabulary::kHeadlineMetric);
  }
  for (auto& entry : by_trial) data.trials.push_back(entry.second);
  return data;
}

std::string where(const Case& c) {
  return c.plant + " plant, scenario " + c.scenario + ", " + c.measurement + " measurement";
}

double median_of(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return statistics::quantile_sorted(values, 0.5);
}

std::size_t skipped_values(const std::vector<TrialValues>& trials) {
  std::size_t count = 0;
  for (const TrialValues& t : trials)
    for (const auto& estimator : t.value)
      for (double v : estimator) count += std::isnan(v);
  return count;
}

/// "one point per trial", or which trials a thinned scatter shows (drawn_stride()).
std::string drawn_points(std::size_t stride) {
  if (stride <= 1) return "one point per trial";
  return "one point per trial for one trial in " + std::to_string(stride) +
         " of those with a finite value, in trial order (at most " +
         std::to_string(kMaxDrawnTrials) + " per estimator; the medians use every trial)";
}

std::string drawn_from(const std::vector<TrialValues>& trials) {
  return "Drawn from " + std::to_string(trials.size()) + " trials; " +
         std::to_string(skipped_values(trials)) + " " + headline().label +
         " values that are NaN (diverged or not stored) are left out.";
}

/// The findings' figure of one measurement configuration: the headline metric's mean ± 95 %
/// CI from the summary, per state (x axis) and estimator (offset markers), one panel per
/// plant × scenario case, on a log axis when the values span more than kLogSpan.
FigureFile summary_figure(const vocabulary::CampaignSummary& summary,
                          const std::string& measurement, const std::vector<Case>& cases,
                          const std::string& fig_dir) {
  const std::vector<EstimatorId>& estimators = summary.campaign.estimators;
  const std::string metric = headline().label;
  const std::string stem = "summary_" + measurement;
  DataFile data(fig_dir + "/" + stem + ".dat");
  std::vector<const Case*> panels;
  for (const Case& c : cases)
    if (c.measurement == measurement) panels.push_back(&c);
  const std::size_t columns = std::min<std::size_t>(2, panels.size());
  const std::size_t rows = (panels.size() + columns - 1) / columns;
  const double count = static_cast<double>(estimators.size());
  std::ostringstream s;
  s << kScriptHead << "set multiplot layout " << rows << "," << columns
    << " margins 0.07,0.98,0.14,0.92 spacing 0.07,0.12 title "
    << gnuplot_string(literal(metric + " (mean ± 95 % CI), " + measurement + " measurement"))
    << "\n"
    << "set xrange [0.5:4.5]\nset xtics ('x_1' 1, 'x_2' 2, 'x_3' 3, 'x_4' 4)\n"
    << "set ylabel " << gnuplot_string(metric) << "\nset pointsize 1.1\n"
    << "set key at screen 0.5, screen 0.01 center bottom horizontal maxrows 1 font ',11'\n";
  bool key_drawn = false;
  for (const Case* c : panels) {
    Range y;
    std::vector<std::array<double, 4>> means(estimators.size()), cis(estimators.size());
    for (std::size_t e = 0; e < estimators.size(); ++e)
      for (int j = 0; j < 4; ++j) {
        const vocabulary::GroupCell* g =
            summary.group(c->id(), estimators[e], j + 1, headline().id);
        means[e][j] = g ? g->stats.mean : kNaN;
        cis[e][j] = g && std::isfinite(g->stats.ci95) ? g->stats.ci95 : 0.0;
        y.add(means[e][j]);
        if (std::isfinite(means[e][j])) y.add(means[e][j] + cis[e][j]);
      }
    // On a log axis a CI reaching zero or below is drawn down to the panel's floor.
    const double floor = y.wants_log() ? y.lo / std::pow(y.hi / y.lo, 0.05) : -kInf;
    std::vector<std::string> clauses;
    for (std::size_t e = 0; e < estimators.size(); ++e) {
      const vocabulary::EstimatorInfo& estimator = info(estimators[e]);
      std::vector<std::vector<double>> points;
      const double offset = 0.6 * ((static_cast<double>(e) + 0.5) / count - 0.5);
      for (int j = 0; j < 4; ++j)
        if (std::isfinite(means[e][j]))
          points.push_back({j + 1 + offset, means[e][j], std::max(means[e][j] - cis[e][j], floor),
                            means[e][j] + cis[e][j]});
      const int index = data.add(
          std::string(estimator.name) + " " + c->key + " x_position mean ci_low ci_high", points);
      if (index >= 0)
        clauses.push_back(data.source(index) + " using 1:2:3:4 with yerrorbars pt 7 lw 2 lc rgb '" +
                          estimator.colour + "' title " + gnuplot_string(estimator.label));
    }
    s << "set title " << gnuplot_string(literal(c->plant + ", " + c->scenario)) << "\n";
    if (clauses.empty()) {
      s << empty_panel("no finite " + metric);
      continue;
    }
    s << y.y_axis() << "plot " << join(clauses) << "\n";
    if (!key_drawn) s << "unset key\n";
    key_drawn = true;
  }
  s << "unset multiplot\n";
  data.write();
  const int height = static_cast<int>(120 + 280 * rows);
  plot(s.str(), fig_dir + "/" + stem, 1100, height);
  return {stem, metric + " per state and estimator, " + measurement + " measurement",
          metric + " of every estimator (" + colour_legend(estimators) +
              ") per state, mean over the trials with its 95 % confidence interval, one panel "
              "per plant and scenario measured by the " +
              measurement +
              " configuration (log axis where a panel's values span more than a factor " +
              significant(Range::kLogSpan, 2) +
              "; on it a CI reaching zero is drawn to the panel's floor). Diverged runs are "
              "left out of the means and counted in the findings.",
          kSummaryFigure};
}

/// The findings' verdicts of one measurement configuration: for the campaign's first
/// estimator against each other one, the paired ratio of the headline metric (first/other,
/// geometric mean with its 95 % CI) per state on a log axis, the margin [1/(1 + δ), 1 + δ] shaded,
/// the colour naming the other estimator and the marker the verdict (filled: a difference
/// beyond the margin, open: equivalent, cross: inconclusive). One panel per plant × scenario.
FigureFile verdict_figure(const vocabulary::CampaignSummary& summary,
                          const std::string& measurement, const std::vector<Case>& cases,
                          const std::string& fig_dir) {
  const std::vector<EstimatorId>& estimators = summary.campaign.estimators;
  const EstimatorId first = estimators.front();
  const std::string metric = headline().label;
  const double margin = summary.campaign.margin;
  const std::string stem = "verdicts_" + measurement;
  DataFile data(fig_dir + "/" + stem + ".dat");
  std::vector<const Case*> panels;
  for (const Case& c : cases)
    if (c.measurement == measurement) panels.push_back(&c);
  const std::size_t columns = std::min<std::size_t>(2, panels.size());
  const std::size_t rows = (panels.size() + columns - 1) / columns;
  const std::size_t others = estimators.size() - 1;
  const std::string first_label = info(first).label;
  // pt 7 a filled circle, 6 an open one, 2 a cross.
  struct Marker {
    const char* title;
    int point_type;
  };
  const Marker beyond{"beyond the margin", 7}, equivalent{"equivalent", 6},
      inconclusive{"inconclusive", 2};
  std::ostringstream s;
  s << kScriptHead << "set multiplot layout " << rows << "," << columns
    << " margins 0.08,0.98,0.13,0.89 spacing 0.07,0.12 title "
    << gnuplot_string(literal(
           metric + " ratio " + first_label + " / other (95 % CI), " + measurement +
           " measurement\n" + beyond.title + ": ●   " + equivalent.title + " (inside the shaded ±" +
           significant(100 * margin, 2) + " %): ○   " + inconclusive.title + ": ×"))
    << "\n"
    << "set xrange [0.5:4.5]\nset xtics ('x_1' 1, 'x_2' 2, 'x_3' 3, 'x_4' 4)\n"
    << "set ylabel " << gnuplot_string(literal(first_label + " / other"))
    << "\nset logscale y\n"
    // Ratios read as "×2", "÷2": tics at the usual ratios rather than at powers of ten only.
    << "set ytics ('0.05' 0.05, '0.1' 0.1, '0.2' 0.2, '0.3' 0.3, '0.5' 0.5, '0.7' 0.7, '1' 1, "
       "'1.5' 1.5, '2' 2, '3' 3, '5' 5, '7' 7, '10' 10, '20' 20, '50' 50)\n"
    << "set key at screen 0.5, screen 0.01 center bottom horizontal maxrows 1 font ',11'\n"
    << "set object 1 rectangle from graph 0, first " << num(1 - margin) << " to graph 1, first "
    << num(1 + margin) << " fillcolor rgb '#d9d9d9' fillstyle solid 0.6 noborder behind\n";
  bool key_drawn = false;
  for (const Case* c : panels) {
    Range y;
    y.add(1 - margin);
    y.add(1 + margin);
    std::vector<std::string> clauses;
    for (std::size_t o = 1; o < estimators.size(); ++o) {
      const vocabulary::EstimatorInfo& other = info(estimators[o]);
      std::map<int, std::vector<std::vector<double>>> by_marker;
      const double offset = 0.5 * ((static_cast<double>(o - 1) + 0.5) / others - 0.5);
      for (int j = 1; j <= 4; ++j) {
        const vocabulary::PairedCell* p =
            summary.pair(c->id(), first, estimators[o], j, headline().id);
        if (!p || !std::isfinite(p->ratio.lo) || !std::isfinite(p->ratio.hi)) continue;
        y.add(p->ratio.lo);
        y.add(p->ratio.hi);
        const statistics::MarginVerdict v = p->verdict;
        const Marker& m = v == statistics::MarginVerdict::Equivalent     ? equivalent
                          : v == statistics::MarginVerdict::Inconclusive ? inconclusive
                                                                         : beyond;
        by_marker[m.point_type].push_back({j + offset, p->ratio.ratio, p->ratio.lo, p->ratio.hi});
      }
      // The pair's key entry: its colour as a line, apart from the verdict markers.
      clauses.push_back("keyentry with lines lw 4 lc rgb '" + std::string(other.colour) +
                        "' title " + gnuplot_string(literal(first_label + " / " + other.label)));
      for (const auto& [point_type, points] : by_marker) {
        const int index =
            data.add(first_label + " / " + other.name + " " + c->key +
                         " x_position ratio ci_low ci_high (pt " + std::to_string(point_type) + ")",
                     points);
        if (index < 0) continue;
        clauses.push_back(data.source(index) + " using 1:2:3:4 with yerrorbars pt " +
                          std::to_string(point_type) + " ps 1.3 lw 2 lc rgb '" + other.colour +
                          "' notitle");
      }
    }
    s << "set title " << gnuplot_string(literal(c->plant + ", " + c->scenario)) << "\n";
    if (clauses.size() == others) {  // key entries only
      s << empty_panel("no paired ratio");
      continue;
    }
    const double factor = std::pow(y.hi / y.lo, 0.06);
    s << "set yrange [" << num(y.lo / factor) << ":" << num(y.hi * factor) << "]\n"
      << "plot " << join(clauses) << ", 1 with lines lc rgb '#555555' dt 2 notitle\n";
    if (!key_drawn) s << "unset key\n";
    key_drawn = true;
  }
  s << "unset multiplot\n";
  data.write();
  const int height = static_cast<int>(140 + 280 * rows);
  plot(s.str(), fig_dir + "/" + stem, 1100, height);
  std::string others_text;
  for (std::size_t o = 1; o < estimators.size(); ++o)
    others_text += std::string(o == 1                       ? ""
                               : o + 1 == estimators.size() ? " and "
                                                            : ", ") +
                   info(estimators[o]).label + " (" + info(estimators[o]).colour_name + ")";
  return {
      stem, "Verdicts of " + first_label + " per state, " + measurement + " measurement",
      "The findings' verdicts of " + first_label + " against " + others_text +
          ": per state the paired ratio of " + metric + " (" + first_label +
          " over the other, the geometric mean over the trials with its 95 % CI) on a log "
          "axis, below 1 where " +
          first_label +
          " is better. The shaded band is the margin "
          "[1/(1 + δ), 1 + δ], δ = " +
          significant(100 * margin, 2) +
          " %: a filled circle lies beyond it (better or worse: the CI clears the band and "
          "the Holm-adjusted test agrees; or the estimator that diverged in any trial of the case, "
          "which loses there on every state), an open circle is equivalent (the CI inside the "
          "band), a cross inconclusive. One panel per plant and scenario measured by the " +
          measurement + " configuration.",
      kSummaryFigure};
}

FigureFile box_figure(const Case& c, const CaseData& data_in, const std::string& fig_dir,
                      std::size_t case_index) {
  const std::vector<TrialValues>& trials = data_in.trials;
  const std::size_t count = data_in.estimators.size();
  const std::string metric = headline().label;
  const std::string stem = "box_" + std::string(headline().name) + "_" + c.key;
  DataFile data(fig_dir + "/" + stem + ".dat");
  std::string tics;
  for (std::size_t e = 0; e < count; ++e)
    tics += (e ? ", '" : "'") + std::string(info(data_in.estimators[e]).label) + "' " +
            std::to_string(e + 1);
  std::ostringstream s;
  s << kScriptHead << "set multiplot layout 1,4 title "
    << gnuplot_string(literal(metric + " per state, " + where(c))) << "\n"
    << "set style boxplot outliers pointtype 7\nset pointsize 0.4\n"
    << "set style fill solid 0.35 border -1\nset boxwidth 0.6\nset xrange [0.4:"
    << num(static_cast<double>(count) + 0.6) << "]\n"
    << "set xtics (" << tics << ")\nunset key\nset ylabel " << gnuplot_string(metric) << "\n";
  for (int j = 0; j < 4; ++j) {
    Range y;
    std::vector<std::string> clauses;
    for (std::size_t e = 0; e < count; ++e) {
      std::vector<std::vector<double>> values;
      for (const TrialValues& t : trials)
        if (std::isfinite(t.value[e][j])) {
          values.push_back({t.value[e][j]});
          y.add(t.value[e][j]);
        }
      const int index = data.add(std::string(info(data_in.estimators[e]).name) + " x" +
                                     std::to_string(j + 1) + " " + headline().name,
                                 values);
      if (index >= 0)
        clauses.push_back(data.source(index) + " using (" + std::to_string(e + 1) +
                          "):1 with boxplot lc rgb '" + info(data_in.estimators[e]).colour + "'");
    }
    s << "set title 'x_" << j + 1 << "'\n";
    if (clauses.empty())
      s << empty_panel("no finite " + metric);
    else
      s << y.y_axis() << "plot " << join(clauses) << "\n";
  }
  s << "unset multiplot\n";
  data.write();
  plot(s.str(), fig_dir + "/" + stem, 1200, 450);
  return {stem, "Box plots of " + metric + " per state and estimator, " + where(c),
          metric + " of each state estimate on the " + where(c) + ": " +
              colour_legend(data_in.estimators) +
              " box plots over the trials (box: quartiles; whiskers: 1.5 interquartile ranges; "
              "points: outliers; log " +
              metric + " axis where a panel's values span more than a factor " +
              significant(Range::kLogSpan, 2) + "). " + drawn_from(trials),
          case_index};
}

FigureFile difference_figure(const Case& c, const CaseData& data_in, std::size_t a, std::size_t b,
                             const std::string& fig_dir, std::size_t case_index) {
  const std::vector<TrialValues>& trials = data_in.trials;
  const vocabulary::EstimatorInfo &first = info(data_in.estimators[a]),
                                  &second = info(data_in.estimators[b]);
  const std::string metric = headline().label;
  const std::string stem = "hist_diff_" + std::string(first.name) + "-" + second.name + "_" + c.key;
  const std::string lower = headline().better == statistics::Better::Lower ? "lower" : "higher";
  DataFile data(fig_dir + "/" + stem + ".dat");
  std::ostringstream s;
  s << kScriptHead << "set multiplot layout 2,2 title "
    << gnuplot_string(literal("Paired " + metric + " difference " + first.label + " − " +
                              second.label + ", " + where(c)))
    << "\n"
    << "set style fill solid 0.5 border -1\nunset key\nset ylabel 'trials'\n"
    << "set xlabel "
    << gnuplot_string(metric + "_{" + first.label + "} − " + metric + "_{" + second.label + "}")
    << "\n";
  std::string counts;
  for (int j = 0; j < 4; ++j) {
    std::vector<double> d;
    for (const TrialValues& t : trials)
      if (std::isfinite(t.value[a][j]) && std::isfinite(t.value[b][j]))
        d.push_back(t.value[a][j] - t.value[b][j]);
    const bool lower_better = headline().better == statistics::Better::Lower;
    const std::size_t wins = std::count_if(
        d.begin(), d.end(), [lower_better](double v) { return lower_better ? v < 0 : v > 0; });
    const std::string tally = std::string(first.label) + " " + lower + " in " +
                              std::to_string(wins) + " of " + std::to_string(d.size());
    counts += std::string(j ? "; " : "") + "x" + std::to_string(j + 1) + ": " + tally;
    s << "set title " << gnuplot_string("x_" + std::to_string(j + 1) + ": " + tally + " trials")
      << "\n";
    if (d.empty()) {
      s << empty_panel("no trial with both " + metric + " finite");
      continue;
    }
    const auto [lo_it, hi_it] = std::minmax_element(d.begin(), d.end());
    const double lo = *lo_it, hi = *hi_it;
    // About √n bins resolve the shape without leaving most bins empty at small n.
    const int bins =
        hi > lo ? std::clamp(static_cast<int>(std::ceil(std::sqrt(d.size()))), 1, 40) : 1;
    const double width = hi > lo ? (hi - lo) / bins : (lo != 0 ? 0.05 * std::abs(lo) : 0.5);
    std::vector<double> count(bins, 0.0);
    for (double v : d)
      ++count[hi > lo ? std::min(bins - 1, static_cast<int>((v - lo) / width)) : 0];
    std::vector<std::vector<double>> rows;
    for (int k = 0; k < bins; ++k)
      rows.push_back({hi > lo ? lo + (k + 0.5) * width : lo, count[k], width});
    const int index = data.add("x" + std::to_string(j + 1) + " bin_centre count width", rows);
    Range x;
    x.add(lo - (hi > lo ? 0 : width));
    x.add(hi + (hi > lo ? 0 : width));
    const bool zero_inside = x.lo <= 0 && 0 <= x.hi;
    if (zero_inside) s << "set arrow 1 from 0, graph 0 to 0, graph 1 nohead dt 2 lw 1.5\n";
    s << "set xrange " << x.padded()
      << "\nset yrange [0:" << num(1.15 * *std::max_element(count.begin(), count.end())) << "]\n"
      << "plot " << data.source(index) << " using 1:2:3 with boxes lc rgb '#1f4e9c'\n";
    if (zero_inside) s << "unset arrow 1\n";
  }
  s << "unset multiplot\n";
  data.write();
  plot(s.str(), fig_dir + "/" + stem, 1000, 750);
  return {stem,
          "Histograms of the paired " + metric + " difference " + first.label + " minus " +
              second.label + ", " + where(c),
          "Paired difference " + metric + "(" + first.label + ") − " + metric + "(" + second.label +
              ") on the same trial, per state, on the " + where(c) + " (" +
              (lower == "lower" ? "negative" : "positive") + ": " + first.label +
              " better; dashed line at 0 when inside the range; " + counts + ").",
          case_index};
}

FigureFile robustness_figure(const Case& c, const CaseData& data_in, const std::string& fig_dir,
                             std::size_t case_index, bool payload) {
  const std::vector<TrialValues>& trials = data_in.trials;
  const std::string metric = headline().label;
  const std::string stem = std::string(payload ? "robust_payload_" : "robust_delta_a_") + c.key;
  const std::string axis = payload ? "sampled payload mass (kg)" : "‖ΔA‖";
  auto x_of = [payload](const TrialValues& t) { return payload ? t.payload : t.delta_a_norm; };
  Range x;
  for (const TrialValues& t : trials) x.add(x_of(t));
  const int bins = x.empty() || x.hi == x.lo ? 1 : kRobustnessBins;
  const double width = bins > 1 ? (x.hi - x.lo) / bins : 0;
  auto bin_of = [&](double v) {
    return bins > 1 ? std::min(bins - 1, static_cast<int>((v - x.lo) / width)) : 0;
  };

  DataFile data(fig_dir + "/" + stem + ".dat");
  std::ostringstream s;
  // One legend for the four panels, below them, so it never hides a point.
  s << kScriptHead << "set multiplot layout 2,2 margins 0.08,0.98,0.13,0.92 spacing 0.08,0.12 "
    << "title "
    << gnuplot_string(
           literal(metric + " vs " + std::string(payload ? "payload" : "‖ΔA‖") + ", " + where(c)))
    << "\n"
    << "set xlabel " << gnuplot_string(axis) << "\nset ylabel " << gnuplot_string(metric)
    << "\nset xrange " << x.padded() << "\n"
    << "set key at screen 0.5, screen 0.01 center bottom horizontal maxrows 1 font ',10'\n";
  bool key_drawn = false;
  std::size_t stride = 1;  // the largest k of the panels' point sets
  for (int j = 0; j < 4; ++j) {
    Range y;
    std::vector<std::string> clauses;
    for (std::size_t e = 0; e < data_in.estimators.size(); ++e) {
      const vocabulary::EstimatorInfo& estimator = info(data_in.estimators[e]);
      std::vector<std::vector<double>> points;
      std::vector<std::vector<double>> in_bin(bins);
      for (const TrialValues& t : trials)
        if (std::isfinite(x_of(t)) && std::isfinite(t.value[e][j])) {
          points.push_back({x_of(t), t.value[e][j]});
          in_bin[bin_of(x_of(t))].push_back(t.value[e][j]);
          y.add(t.value[e][j]);
        }
      stride = std::max(stride, drawn_stride(points.size()));
      points = every_kth(points, drawn_stride(points.size()));
      std::vector<std::vector<double>> medians;
      for (int k = 0; k < bins; ++k)
        if (!in_bin[k].empty())
          medians.push_back({bins > 1 ? x.lo + (k + 0.5) * width : x.lo, median_of(in_bin[k])});
      const std::string name = std::string(estimator.name) + " x" + std::to_string(j + 1);
      const int point_index = data.add(name + " points: x " + headline().name, points);
      const int median_index = data.add(name + " binned median: bin_centre median", medians);
      if (point_index >= 0)
        clauses.push_back(data.source(point_index) + " using 1:2 with points pt 6 ps 0.6 lc rgb '" +
                          estimator.colour + "' title " +
                          gnuplot_string(estimator.label + std::string(" (one trial)")));
      if (median_index >= 0)
        clauses.push_back(data.source(median_index) +
                          " using 1:2 with linespoints lw 2.5 pt 7 ps 0.9 lc rgb '" +
                          estimator.colour + "' title " +
                          gnuplot_string(estimator.label + std::string(" binned median")));
    }
    s << "set title 'x_" << j + 1 << "'\n";
    if (clauses.empty()) {
      s << empty_panel("no finite " + metric);
      continue;
    }
    s << y.y_axis() << "plot " << join(clauses) << "\n";
    if (!key_drawn) s << "unset key\n";
    key_drawn = true;
  }
  s << "unset multiplot\n";
  data.write();
  plot(s.str(), fig_dir + "/" + stem, 1000, 850);
  const std::string span = x.empty() ? std::string("no finite value")
                                     : "[" + significant(x.lo) + ", " + significant(x.hi) + "]";
  return {stem,
          "Scatter of " + metric + " against " + std::string(payload ? "payload mass" : "‖ΔA‖") +
              " with binned medians, " + where(c),
          metric + " of each state against the trial's " + axis + " on the " + where(c) + ": " +
              drawn_points(stride) + ", " + colour_legend(data_in.estimators) +
              ", with the median in " + std::to_string(bins) + " equal-width bin" +
              (bins > 1 ? "s" : "") + " over " + span + " (bins without a trial are skipped; log " +
              metric + " axis where a panel's values span more than a factor " +
              significant(Range::kLogSpan, 2) + "). " + drawn_from(trials),
          case_index};
}

FigureFile convergence_figure(const Case& c, const CaseData& data_in, const std::string& fig_dir,
                              std::size_t case_index) {
  const std::vector<TrialValues>& trials = data_in.trials;
  const std::size_t count = data_in.estimators.size();
  const std::string metric = headline().label;
  const std::string stem = "convergence_" + c.key;
  DataFile data(fig_dir + "/" + stem + ".dat");
  // The first bands (t quantile 12.7 at two trials) would flatten the rest of the curve,
  // so the y range covers the running mean and the band from this many trials on.
  constexpr long kBandRangeFrom = 5;
  std::ostringstream s;
  // One panel per state (rows) and estimator (columns): the estimators' errors can differ by
  // orders of magnitude, and each band must be readable on its own scale.
  std::size_t stride = 1;  // the largest k of the panels' curves
  s << kScriptHead << "set multiplot layout 4," << count << " title "
    << gnuplot_string(
           literal("Monte Carlo mean of " + metric + " with running 95 % CI, " + where(c)))
    << "\n"
    << "unset key\nset ylabel " << gnuplot_string("mean " + metric) << "\n";
  for (int j = 0; j < 4; ++j)
    for (std::size_t e = 0; e < count; ++e) {
      const vocabulary::EstimatorInfo& estimator = info(data_in.estimators[e]);
      const long finite = std::count_if(trials.begin(), trials.end(), [&](const TrialValues& t) {
        return std::isfinite(t.value[e][j]);
      });
      // The running mean and its confidence band in trial order, from the statistics library.
      std::vector<std::vector<double>> means, band;
      Range y;
      statistics::RunningMoments moments;
      for (const TrialValues& t : trials) {
        const double v = t.value[e][j];
        if (!std::isfinite(v)) continue;
        moments.add(v);
        const auto k = static_cast<double>(moments.n());
        means.push_back({k, moments.mean()});
        y.add(moments.mean());
        if (moments.n() < 2) continue;
        const double half = statistics::ci95_half_width(moments);
        band.push_back({k, moments.mean() - half, moments.mean() + half});
        if (moments.n() >= kBandRangeFrom || finite < kBandRangeFrom) {
          y.add(moments.mean() - half);
          y.add(moments.mean() + half);
        }
      }
      const std::string name = std::string(estimator.name) + " x" + std::to_string(j + 1);
      stride = std::max(stride, drawn_stride(means.size()));
      const int band_index = data.add(name + " trials mean-ci95 mean+ci95",
                                      every_kth(band, drawn_stride(band.size())));
      const int mean_index =
          data.add(name + " trials running_mean", every_kth(means, drawn_stride(means.size())));
      std::vector<std::string> clauses;
      if (band_index >= 0)
        clauses.push_back(data.source(band_index) +
                          " using 1:2:3 with filledcurves fs transparent solid 0.25 noborder lc "
                          "rgb '" +
                          estimator.colour + "'");
      if (mean_index >= 0)
        clauses.push_back(data.source(mean_index) + " using 1:2 with " +
                          (means.size() > 1 ? "lines lw 2" : "points pt 7") + " lc rgb '" +
                          estimator.colour + "'");
      s << "set title " << gnuplot_string("x_" + std::to_string(j + 1) + ", " + estimator.label)
        << "\n"
        << (j == 3 ? "set xlabel " +
                         gnuplot_string("trials with finite " + metric + " (trial order)") + "\n"
                   : std::string("unset xlabel\n"));
      if (clauses.empty()) {
        s << empty_panel("no finite " + metric);
        continue;
      }
      const std::int64_t k = moments.n();
      s << "set xrange " << (k > 1 ? "[1:" + std::to_string(k) + "]" : std::string("[0.5:1.5]"))
        << "\nset yrange " << y.padded() << "\nplot " << join(clauses) << "\n";
    }
  s << "unset multiplot\n";
  data.write();
  plot(s.str(), fig_dir + "/" + stem, 1000, 1200);
  return {stem,
          "Convergence of the Monte Carlo mean of " + metric + " with its 95 % CI, " + where(c),
          "Running mean of the " + metric + " of each state (rows) for " +
              colour_legend(data_in.estimators) +
              " (columns, in that order) over the trials in trial order on the " + where(c) +
              ", with the running 95 % confidence interval of the mean (shaded; Student t, from "
              "two trials on). The y range covers the band from " +
              std::to_string(kBandRangeFrom) + " trials on." +
              (stride > 1 ? " The curves are drawn at one trial in " + std::to_string(stride) +
                                " and at the last."
                          : std::string()) +
              " " + drawn_from(trials),
          case_index};
}

FigureFile series_figure(const Case& c, const vocabulary::RepresentativeTrial& r,
                         const std::vector<EstimatorId>& estimators, const std::string& stem,
                         const std::string& fig_dir, std::size_t case_index) {
  std::ostringstream csv;
  const std::vector<std::string>& names = vocabulary::series_columns();
  csv << names[vocabulary::kSeriesTime];
  for (int j = 0; j < 4; ++j) csv << ',' << names[vocabulary::series_truth(j)];
  for (EstimatorId e : estimators)
    for (int j = 0; j < 4; ++j) csv << ',' << names[vocabulary::series_estimate(e, j)];
  csv << '\n';
  for (const vocabulary::SeriesRow& row : r.rows) {
    csv << num(row[vocabulary::kSeriesTime]);
    for (int j = 0; j < 4; ++j) csv << ',' << num(row[vocabulary::series_truth(j)]);
    for (EstimatorId e : estimators)
      for (int j = 0; j < 4; ++j) csv << ',' << num(row[vocabulary::series_estimate(e, j)]);
    csv << '\n';
  }
  const std::string csv_path = fig_dir + "/" + stem + ".csv";
  write_text(csv_path, csv.str());
  const std::string title = where(c) + ", trial " + std::to_string(r.trial);
  plot_trial_series(csv_path, fig_dir + "/" + stem, literal(title), estimators, r.rows.size());
  std::string legend;
  for (std::size_t e = 0; e < estimators.size(); ++e)
    legend +=
        std::string(e ? ", " : "") + info(estimators[e]).label + " (" + trial_series_style(e) + ")";
  return {stem,
          "Time series of trial " + std::to_string(r.trial) + ": the true state and the estimates",
          "Representative trial " + std::to_string(r.trial) + " on the " + where(c) +
              ": the true state (blue) against the estimates of " + legend +
              ", one panel per state, " + std::to_string(r.rows.size()) +
              " samples from t = " + significant(r.rows.front()[vocabulary::kSeriesTime]) +
              " s to " + significant(r.rows.back()[vocabulary::kSeriesTime]) + " s.",
          case_index};
}

}  // namespace

namespace {

/// Reads width and height from the viewBox gnuplot writes at the top of an SVG.
void read_svg_size(const std::string& svg_path, FigureFile& figure) {
  std::ifstream in(svg_path);
  std::string head(512, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const auto at = head.find("viewBox=\"");
  double x = 0, y = 0, w = 0, h = 0;
  if (at != std::string::npos &&
      std::sscanf(head.c_str() + at + 9, "%lf %lf %lf %lf", &x, &y, &w, &h) == 4) {
    figure.width = static_cast<int>(std::lround(w));
    figure.height = static_cast<int>(std::lround(h));
  }
}

}  // namespace

std::vector<FigureFile> draw_figures(const ReportInput& input, const std::vector<Case>& cases,
                                     const std::string& fig_dir) {
  // Each figure is an independent gnuplot process writing its own files, so the figures are
  // drawn by a few worker threads (most of the report's time is spent in gnuplot).
  const std::vector<EstimatorId>& estimators = input.summary.campaign.estimators;
  std::vector<CaseData> data(cases.size());
  std::vector<std::function<FigureFile()>> jobs;
  // The series figures (20 curves of every sample) take gnuplot 2-3 times longer than the
  // others: started first, they do not leave one worker drawing alone at the end. (The
  // figures keep their order in the report whatever order they are drawn in.)
  std::vector<std::size_t> series_jobs;
  std::vector<std::string> measurements;
  for (const Case& c : cases)
    if (std::find(measurements.begin(), measurements.end(), c.measurement) == measurements.end())
      measurements.push_back(c.measurement);
  if (input.summary.sweep.active()) jobs = sweep_figure_jobs(input.summary, fig_dir);
  // The verdicts first (the answer), then the means behind them.
  if (!input.summary.sweep.active() && !input.summary.paired.empty() &&
      input.summary.campaign.estimators.size() > 1)
    for (const std::string& m : measurements)
      jobs.push_back([&input, m, &cases, &fig_dir] {
        return verdict_figure(input.summary, m, cases, fig_dir);
      });
  if (!input.summary.sweep.active() && !input.summary.groups.empty())
    for (const std::string& m : measurements)
      jobs.push_back([&input, m, &cases, &fig_dir] {
        return summary_figure(input.summary, m, cases, fig_dir);
      });
  for (std::size_t i = 0; i < cases.size() && !input.summary.sweep.active(); ++i) {
    const Case& c = cases[i];
    data[i] = case_data(input.rows, c, estimators);
    const CaseData& d = data[i];
    if (!d.trials.empty()) {
      jobs.push_back([&c, &d, &fig_dir, i] { return box_figure(c, d, fig_dir, i); });
      for (const auto& [a, b] : vocabulary::comparisons_of(estimators)) {
        const auto position = [&d](EstimatorId e) {
          return static_cast<std::size_t>(std::find(d.estimators.begin(), d.estimators.end(), e) -
                                          d.estimators.begin());
        };
        jobs.push_back([&c, &d, &fig_dir, i, pa = position(a), pb = position(b)] {
          return difference_figure(c, d, pa, pb, fig_dir, i);
        });
      }
      jobs.push_back([&c, &d, &fig_dir, i] { return robustness_figure(c, d, fig_dir, i, true); });
      jobs.push_back([&c, &d, &fig_dir, i] { return robustness_figure(c, d, fig_dir, i, false); });
      jobs.push_back([&c, &d, &fig_dir, i] { return convergence_figure(c, d, fig_dir, i); });
    }
    int copies = 0;
    for (const vocabulary::RepresentativeTrial& r : input.representative) {
      if (!c.holds(r) || r.rows.empty()) continue;
      std::string stem =
          "series_" + c.key + (copies ? "-" + std::to_string(copies + 1) : std::string());
      ++copies;
      series_jobs.push_back(jobs.size());
      jobs.push_back([&c, &r, &estimators, stem, &fig_dir, i] {
        return series_figure(c, r, estimators, stem, fig_dir, i);
      });
    }
  }

  std::vector<std::size_t> order = series_jobs;
  for (std::size_t j = 0; j < jobs.size(); ++j)
    if (std::find(series_jobs.begin(), series_jobs.end(), j) == series_jobs.end())
      order.push_back(j);
  std::vector<FigureFile> figures(jobs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto work = [&] {
    for (std::size_t n; !failed && (n = next++) < jobs.size();) try {
        const std::size_t j = order[n];
        figures[j] = jobs[j]();
        read_svg_size(fig_dir + "/" + figures[j].stem + ".svg", figures[j]);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
      }
  };
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t workers = std::max<std::size_t>(
      1, std::min<std::size_t>(jobs.size(), input.threads > 0 ? input.threads : cores));
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(work);
  work();
  for (std::thread& thread : threads) thread.join();
  if (first_error) std::rethrow_exception(first_error);
  return figures;
}

}  // namespace hinfmc::reports::detail
