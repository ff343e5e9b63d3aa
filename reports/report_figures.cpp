#include "reports/report_figures.hpp"

#include <algorithm>
#include <atomic>
#include <boost/math/distributions/students_t.hpp>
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

#include "reports/gnuplot.hpp"
#include "reports/trial_figure.hpp"

namespace hinfmc::reports::detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const char* const kPlotLabels[2] = {"H∞", "EKF"};
const char* const kColours[2] = {"#c0392b", "#27ae60"};

/// Names from the campaign must print literally, but gnuplot's enhanced text mode reads
/// ^ _ @ & ~ { } as markup; in a single-quoted string a backslash makes each one literal.
std::string literal(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (std::strchr("^_@&~{}\\", c)) out += '\\';
    out += c;
  }
  return out;
}

/// Full precision so a data file reproduces the figure exactly; gnuplot reads "NaN".
std::string num(double value) {
  if (std::isnan(value)) return "NaN";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

/// A gnuplot data file of index blocks separated by two blank lines. Only non-empty blocks
/// are written: gnuplot's boxplot (and a plot whose every clause is empty) fails on a
/// clause without a valid point, so a caller leaves out the clause of an empty block.
class DataFile {
 public:
  explicit DataFile(std::string path) : path_(std::move(path)) {}

  /// Appends a block; returns its gnuplot index, or -1 when `rows` is empty.
  int add(const std::string& comment, const std::vector<std::vector<double>>& rows) {
    if (rows.empty()) return -1;
    if (blocks_ > 0) text_ += "\n\n";
    text_ += "# " + comment + "\n";
    for (const auto& row : rows) {
      for (std::size_t i = 0; i < row.size(); ++i) text_ += (i ? " " : "") + num(row[i]);
      text_ += '\n';
    }
    return blocks_++;
  }
  void write() const { write_text(path_, text_.empty() ? "# no finite values\n" : text_); }
  std::string source(int index) const { return quoted(path_) + " index " + std::to_string(index); }

 private:
  std::string path_, text_;
  int blocks_ = 0;
};

/// The finite extent of some values, turned into an explicit gnuplot range: explicit ranges
/// keep gnuplot from warning about (and resizing) empty autoscaled ranges, e.g. one trial.
struct Range {
  double lo = kInf, hi = -kInf;
  void add(double value) {
    if (!std::isfinite(value)) return;
    lo = std::min(lo, value);
    hi = std::max(hi, value);
  }
  bool empty() const { return lo > hi; }
  /// Positive values spanning more than kLogSpan read better on a log axis: the H∞ and EKF
  /// errors can differ by one or two orders of magnitude, which flattens one of them.
  bool wants_log() const { return !empty() && lo > 0 && hi / lo > kLogSpan; }
  std::string padded(bool log = false) const {
    double a = 0, b = 1;
    if (log && wants_log()) {
      const double factor = std::pow(hi / lo, 0.05);
      a = lo / factor;
      b = hi * factor;
    } else if (!empty()) {
      const double pad = hi > lo ? 0.05 * (hi - lo) : (lo != 0 ? 0.05 * std::abs(lo) : 0.5);
      a = lo - pad;
      b = hi + pad;
    }
    return "[" + num(a) + ":" + num(b) + "]";
  }
  /// The y axis settings of a panel: log scale when wanted, and the explicit range.
  std::string y_axis() const {
    return std::string(wants_log() ? "set logscale y\n" : "unset logscale y\n") + "set yrange " +
           padded(true) + "\n";
  }
  static constexpr double kLogSpan = 30;
};

/// The RMSE of one trial of a case, indexed [estimator][state − 1]; NaN where not stored
/// or diverged.
struct TrialRmse {
  long long trial = 0;
  double payload = kNaN, delta_a_norm = kNaN;
  double rmse[2][4];
};

std::vector<TrialRmse> trial_rmse(const std::vector<MetricRow>& rows, const Case& c) {
  std::map<long long, TrialRmse> by_trial;  // ordered: the convergence figure needs trial order
  for (const MetricRow& row : rows) {
    if (row.plant != c.plant || row.scenario != c.scenario || row.state < 1 || row.state > 4)
      continue;
    const int e = row.estimator == kEstimators[0] ? 0 : row.estimator == kEstimators[1] ? 1 : -1;
    if (e < 0) continue;
    auto [it, inserted] = by_trial.try_emplace(row.trial);
    TrialRmse& t = it->second;
    if (inserted) {
      t.trial = row.trial;
      std::fill(&t.rmse[0][0], &t.rmse[0][0] + 8, kNaN);
    }
    t.payload = row.payload;
    t.delta_a_norm = row.delta_a_norm;
    t.rmse[e][row.state - 1] = row.rmse;
  }
  std::vector<TrialRmse> trials;
  for (auto& entry : by_trial) trials.push_back(entry.second);
  return trials;
}

std::string where(const Case& c) {
  return c.plant + " plant, scenario " + c.scenario;
}

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : ", ") + part;
  return out;
}

/// A panel that says why it is empty instead of failing the whole figure.
std::string empty_panel(const std::string& message) {
  return "unset logscale y\nset label 1 " + quoted(message) +
         " at graph 0.5, graph 0.5 center\nplot [0:1] [0:1] 2 notitle\nunset label 1\n";
}

const char* const kScriptHead = "set encoding utf8\nset grid\nset key top right font ',9'\n";

double median_of(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size(), m = n / 2;
  return n % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
}

std::size_t skipped_values(const std::vector<TrialRmse>& trials) {
  std::size_t count = 0;
  for (const TrialRmse& t : trials)
    for (const auto& estimator : t.rmse)
      for (double v : estimator) count += std::isnan(v);
  return count;
}

std::string drawn_from(const std::vector<TrialRmse>& trials) {
  return "Drawn from " + std::to_string(trials.size()) + " trials; " +
         std::to_string(skipped_values(trials)) +
         " RMSE values that are NaN (diverged or not stored) are left out.";
}

FigureFile box_figure(const Case& c, const std::vector<TrialRmse>& trials,
                      const std::string& fig_dir, std::size_t case_index) {
  const std::string stem = "box_rmse_" + c.key;
  DataFile data(fig_dir + "/" + stem + ".dat");
  std::ostringstream s;
  s << kScriptHead << "set multiplot layout 1,4 title "
    << quoted(literal("RMSE per state, " + where(c))) << "\n"
    << "set style boxplot outliers pointtype 7\nset pointsize 0.4\n"
    << "set style fill solid 0.35 border -1\nset boxwidth 0.6\nset xrange [0.4:2.6]\n"
    << "set xtics ('H∞' 1, 'EKF' 2)\nunset key\nset ylabel 'RMSE'\n";
  for (int j = 0; j < 4; ++j) {
    Range y;
    std::vector<std::string> clauses;
    for (int e = 0; e < 2; ++e) {
      std::vector<std::vector<double>> values;
      for (const TrialRmse& t : trials)
        if (std::isfinite(t.rmse[e][j])) {
          values.push_back({t.rmse[e][j]});
          y.add(t.rmse[e][j]);
        }
      const int index =
          data.add(std::string(kEstimators[e]) + " x" + std::to_string(j + 1) + " rmse", values);
      if (index >= 0)
        clauses.push_back(data.source(index) + " using (" + std::to_string(e + 1) +
                          "):1 with boxplot lc rgb '" + kColours[e] + "'");
    }
    s << "set title 'x_" << j + 1 << "'\n";
    if (clauses.empty())
      s << empty_panel("no finite RMSE");
    else
      s << y.y_axis() << "plot " << join(clauses) << "\n";
  }
  s << "unset multiplot\n";
  data.write();
  plot(s.str(), fig_dir + "/" + stem, 1200, 450);
  return {
      stem, "Box plots of RMSE per state, H∞ vs EKF, " + where(c),
      "RMSE of each state estimate on the " + where(c) +
          ": H∞ (red) and EKF (green) box plots over the trials (box: quartiles; whiskers: "
          "1.5 interquartile ranges; points: outliers; log RMSE axis where a panel's values span "
          "more than a factor " +
          significant(Range::kLogSpan, 2) + "). " + drawn_from(trials),
      case_index};
}

FigureFile difference_figure(const Case& c, const std::vector<TrialRmse>& trials,
                             const std::string& fig_dir, std::size_t case_index) {
  const std::string stem = "hist_diff_" + c.key;
  DataFile data(fig_dir + "/" + stem + ".dat");
  std::ostringstream s;
  s << kScriptHead << "set multiplot layout 2,2 title "
    << quoted(literal("Paired RMSE difference H∞ − EKF, " + where(c))) << "\n"
    << "set style fill solid 0.5 border -1\nunset key\nset ylabel 'trials'\n"
    << "set xlabel 'RMSE_{H∞} − RMSE_{EKF}'\n";
  std::string counts;
  for (int j = 0; j < 4; ++j) {
    std::vector<double> d;
    for (const TrialRmse& t : trials)
      if (std::isfinite(t.rmse[0][j]) && std::isfinite(t.rmse[1][j]))
        d.push_back(t.rmse[0][j] - t.rmse[1][j]);
    const std::size_t wins = std::count_if(d.begin(), d.end(), [](double v) { return v < 0; });
    counts += std::string(j ? "; " : "") + "x" + std::to_string(j + 1) + ": H∞ lower in " +
              std::to_string(wins) + " of " + std::to_string(d.size());
    s << "set title 'x_" << j + 1 << ": H∞ lower in " << wins << " of " << d.size() << " trials'\n";
    if (d.empty()) {
      s << empty_panel("no trial with both RMSE finite");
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
    for (int b = 0; b < bins; ++b)
      rows.push_back({hi > lo ? lo + (b + 0.5) * width : lo, count[b], width});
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
  return {stem, "Histograms of the paired RMSE difference H∞ minus EKF, " + where(c),
          "Paired difference RMSE(H∞) − RMSE(EKF) on the same trial, per state, on the " +
              where(c) + " (negative: H∞ better; dashed line at 0 when inside the range; " +
              counts + ").",
          case_index};
}

FigureFile robustness_figure(const Case& c, const std::vector<TrialRmse>& trials,
                             const std::string& fig_dir, std::size_t case_index, bool payload) {
  const std::string stem = std::string(payload ? "robust_payload_" : "robust_delta_a_") + c.key;
  const std::string axis = payload ? "sampled payload mass (kg)" : "‖ΔA‖";
  auto x_of = [payload](const TrialRmse& t) { return payload ? t.payload : t.delta_a_norm; };
  Range x;
  for (const TrialRmse& t : trials) x.add(x_of(t));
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
    << quoted(literal("RMSE vs " + std::string(payload ? "payload" : "‖ΔA‖") + ", " + where(c)))
    << "\n"
    << "set xlabel " << quoted(axis) << "\nset ylabel 'RMSE'\nset xrange " << x.padded() << "\n"
    << "set key at screen 0.5, screen 0.01 center bottom horizontal maxrows 1 font ',10'\n";
  bool key_drawn = false;
  for (int j = 0; j < 4; ++j) {
    Range y;
    std::vector<std::string> clauses;
    for (int e = 0; e < 2; ++e) {
      std::vector<std::vector<double>> points;
      std::vector<std::vector<double>> in_bin(bins);
      for (const TrialRmse& t : trials)
        if (std::isfinite(x_of(t)) && std::isfinite(t.rmse[e][j])) {
          points.push_back({x_of(t), t.rmse[e][j]});
          in_bin[bin_of(x_of(t))].push_back(t.rmse[e][j]);
          y.add(t.rmse[e][j]);
        }
      std::vector<std::vector<double>> medians;
      for (int b = 0; b < bins; ++b)
        if (!in_bin[b].empty())
          medians.push_back({bins > 1 ? x.lo + (b + 0.5) * width : x.lo, median_of(in_bin[b])});
      const std::string name = std::string(kEstimators[e]) + " x" + std::to_string(j + 1);
      const int point_index = data.add(name + " points: x rmse", points);
      const int median_index = data.add(name + " binned median: bin_centre median", medians);
      if (point_index >= 0)
        clauses.push_back(data.source(point_index) + " using 1:2 with points pt 6 ps 0.6 lc rgb '" +
                          kColours[e] + "' title '" + kPlotLabels[e] + " (one trial)'");
      if (median_index >= 0)
        clauses.push_back(data.source(median_index) +
                          " using 1:2 with linespoints lw 2.5 pt 7 ps 0.9 lc rgb '" + kColours[e] +
                          "' title '" + kPlotLabels[e] + " binned median'");
    }
    s << "set title 'x_" << j + 1 << "'\n";
    if (clauses.empty()) {
      s << empty_panel("no finite RMSE");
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
          "Scatter of RMSE against " + std::string(payload ? "payload mass" : "‖ΔA‖") +
              " with binned medians, " + where(c),
          "RMSE of each state against the trial's " + axis + " on the " + where(c) +
              ": one point per trial, H∞ red and EKF green, with the median in " +
              std::to_string(bins) + " equal-width bin" + (bins > 1 ? "s" : "") + " over " + span +
              " (bins without a trial are skipped; log RMSE axis where a panel's values span more "
              "than a factor " +
              significant(Range::kLogSpan, 2) + "). " + drawn_from(trials),
          case_index};
}

FigureFile convergence_figure(const Case& c, const std::vector<TrialRmse>& trials,
                              const std::string& fig_dir, std::size_t case_index) {
  const std::string stem = "convergence_" + c.key;
  DataFile data(fig_dir + "/" + stem + ".dat");
  // The first bands (t quantile 12.7 at two trials) would flatten the rest of the curve,
  // so the y range covers the running mean and the band from this many trials on.
  constexpr long kBandRangeFrom = 5;
  std::ostringstream s;
  // One panel per state (rows) and estimator (columns): the two estimators' errors can
  // differ by orders of magnitude, and each band must be readable on its own scale.
  s << kScriptHead << "set multiplot layout 4,2 title "
    << quoted(literal("Monte Carlo mean of RMSE with running 95 % CI, " + where(c))) << "\n"
    << "unset key\nset ylabel 'mean RMSE'\n";
  for (int j = 0; j < 4; ++j)
    for (int e = 0; e < 2; ++e) {
      const long finite = std::count_if(trials.begin(), trials.end(), [&](const TrialRmse& t) {
        return std::isfinite(t.rmse[e][j]);
      });
      // Welford's update: the running mean and variance in one pass, in trial order.
      std::vector<std::vector<double>> means, band;
      Range y;
      double mean = 0, m2 = 0;
      long k = 0;
      for (const TrialRmse& t : trials) {
        const double v = t.rmse[e][j];
        if (!std::isfinite(v)) continue;
        ++k;
        const double delta = v - mean;
        mean += delta / static_cast<double>(k);
        m2 += delta * (v - mean);
        means.push_back({static_cast<double>(k), mean});
        y.add(mean);
        if (k < 2) continue;
        const boost::math::students_t_distribution<double> student(static_cast<double>(k - 1));
        const double half = boost::math::quantile(student, 0.975) *
                            std::sqrt(m2 / static_cast<double>(k - 1)) /
                            std::sqrt(static_cast<double>(k));
        band.push_back({static_cast<double>(k), mean - half, mean + half});
        if (k >= kBandRangeFrom || finite < kBandRangeFrom) {
          y.add(mean - half);
          y.add(mean + half);
        }
      }
      const std::string name = std::string(kEstimators[e]) + " x" + std::to_string(j + 1);
      const int band_index = data.add(name + " trials mean-ci95 mean+ci95", band);
      const int mean_index = data.add(name + " trials running_mean", means);
      std::vector<std::string> clauses;
      if (band_index >= 0)
        clauses.push_back(data.source(band_index) +
                          " using 1:2:3 with filledcurves fs transparent solid 0.25 noborder lc "
                          "rgb '" +
                          kColours[e] + "'");
      if (mean_index >= 0)
        clauses.push_back(data.source(mean_index) + " using 1:2 with " +
                          (means.size() > 1 ? "lines lw 2" : "points pt 7") + " lc rgb '" +
                          kColours[e] + "'");
      s << "set title 'x_" << j + 1 << ", " << kPlotLabels[e] << "'\n"
        << (j == 3 ? "set xlabel 'trials with finite RMSE (trial order)'\n" : "unset xlabel\n");
      if (clauses.empty()) {
        s << empty_panel("no finite RMSE");
        continue;
      }
      s << "set xrange " << (k > 1 ? "[1:" + std::to_string(k) + "]" : std::string("[0.5:1.5]"))
        << "\nset yrange " << y.padded() << "\nplot " << join(clauses) << "\n";
    }
  s << "unset multiplot\n";
  data.write();
  plot(s.str(), fig_dir + "/" + stem, 1000, 1200);
  return {stem, "Convergence of the Monte Carlo mean of RMSE with its 95 % CI, " + where(c),
          "Running mean of the RMSE of each state (rows) for H∞ (left, red) and the EKF (right, "
          "green) over the trials in trial order on the " +
              where(c) +
              ", with the running 95 % confidence interval of the mean (shaded; Student t, from "
              "two trials on). The y range covers the band from " +
              std::to_string(kBandRangeFrom) + " trials on. " + drawn_from(trials),
          case_index};
}

FigureFile series_figure(const Case& c, const RepresentativeTrial& r, const std::string& stem,
                         const std::string& fig_dir, std::size_t case_index) {
  std::ostringstream csv;
  csv << "t,x1,x2,x3,x4,hinf_x1,hinf_x2,hinf_x3,hinf_x4,ekf_x1,ekf_x2,ekf_x3,ekf_x4\n";
  for (const SeriesRow& row : r.rows) {
    csv << num(row.t);
    for (const double* column : {row.x, row.hinf, row.ekf})
      for (int j = 0; j < 4; ++j) csv << ',' << num(column[j]);
    csv << '\n';
  }
  const std::string csv_path = fig_dir + "/" + stem + ".csv";
  write_text(csv_path, csv.str());
  const std::string title = where(c) + ", trial " + std::to_string(r.trial);
  plot_trial_series(csv_path, fig_dir + "/" + stem, literal(title));
  return {stem, "Time series of trial " + std::to_string(r.trial) + ": true state, H∞ and EKF",
          "Representative trial " + std::to_string(r.trial) + " on the " + where(c) +
              ": the true state (blue) against the H∞ (red, dashed) and EKF (green, dotted) "
              "estimates, one panel per state, " +
              std::to_string(r.rows.size()) + " samples from t = " + significant(r.rows.front().t) +
              " s to " + significant(r.rows.back().t) + " s.",
          case_index};
}

}  // namespace

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
}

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

std::vector<FigureFile> draw_figures(const ReportInput& input, const std::vector<Case>& cases,
                                     const std::string& fig_dir) {
  // Each figure is an independent gnuplot process writing its own files, so the figures are
  // drawn by a few worker threads (most of the report's time is spent in gnuplot).
  std::vector<std::vector<TrialRmse>> trials(cases.size());
  std::vector<std::function<FigureFile()>> jobs;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    trials[i] = trial_rmse(input.rows, c);
    const std::vector<TrialRmse>& t = trials[i];
    if (!t.empty()) {
      jobs.push_back([&c, &t, &fig_dir, i] { return box_figure(c, t, fig_dir, i); });
      jobs.push_back([&c, &t, &fig_dir, i] { return difference_figure(c, t, fig_dir, i); });
      jobs.push_back([&c, &t, &fig_dir, i] { return robustness_figure(c, t, fig_dir, i, true); });
      jobs.push_back([&c, &t, &fig_dir, i] { return robustness_figure(c, t, fig_dir, i, false); });
      jobs.push_back([&c, &t, &fig_dir, i] { return convergence_figure(c, t, fig_dir, i); });
    }
    int copies = 0;
    for (const RepresentativeTrial& r : input.representative) {
      if (r.plant != c.plant || r.scenario != c.scenario || r.rows.empty()) continue;
      std::string stem =
          "series_" + c.key + (copies ? "-" + std::to_string(copies + 1) : std::string());
      ++copies;
      jobs.push_back([&c, &r, stem, &fig_dir, i] { return series_figure(c, r, stem, fig_dir, i); });
    }
  }

  std::vector<FigureFile> figures(jobs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto work = [&] {
    for (std::size_t j; !failed && (j = next++) < jobs.size();) try {
        figures[j] = jobs[j]();
        read_svg_size(fig_dir + "/" + figures[j].stem + ".svg", figures[j]);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
      }
  };
  const std::size_t workers =
      std::min<std::size_t>(jobs.size(), std::max(2u, std::thread::hardware_concurrency()));
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(work);
  work();
  for (std::thread& thread : threads) thread.join();
  if (first_error) std::rethrow_exception(first_error);
  return figures;
}

}  // namespace hinfmc::reports::detail
