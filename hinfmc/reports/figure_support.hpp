#pragma once
// Internal to reports/: what every gnuplot figure of the report is built from — number and
// text formatting for gnuplot scripts, data files of index blocks, explicit axis ranges.
//
// Thread safety: pure functions and plain values.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "hinfmc/reports/gnuplot.hpp"
#include "hinfmc/reports/text_file.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"
#include "hinfmc/vocabulary/metric_table.hpp"

namespace hinfmc::reports::detail {

using vocabulary::EstimatorId;
using vocabulary::info;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
using vocabulary::EstimatorId;
using vocabulary::info;

/// The headline metric's names, as the figures print them.
inline const vocabulary::MetricInfo& headline() {
  return info(vocabulary::kHeadlineMetric);
}

/// Names from the campaign must print literally, but gnuplot's enhanced text mode reads
/// ^ _ @ & ~ { } as markup; a backslash before each makes it literal (gnuplot_string keeps
/// the backslash in the string's value).
inline std::string literal(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (std::strchr("^_@&~{}\\", c)) out += '\\';
    out += c;
  }
  return out;
}

/// Full precision so a data file reproduces the figure exactly; gnuplot reads "NaN".
inline std::string num(double value) {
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
  std::string source(int index) const {
    return gnuplot_path(path_) + " index " + std::to_string(index);
  }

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

inline std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : ", ") + part;
  return out;
}

/// A panel that says why it is empty instead of failing the whole figure.
inline std::string empty_panel(const std::string& message) {
  return "unset logscale y\nset label 1 " + gnuplot_string(message) +
         " at graph 0.5, graph 0.5 center\nplot [0:1] [0:1] 2 notitle\nunset label 1\n";
}

inline const char* const kScriptHead = "set encoding utf8\nset grid\nset key top right font ',9'\n";

/// "H∞ (red) and EKF (green)": the estimators with their figure colours, for captions.
inline std::string colour_legend(const std::vector<EstimatorId>& estimators) {
  std::string text;
  for (std::size_t e = 0; e < estimators.size(); ++e)
    text += std::string(e == 0                       ? ""
                        : e + 1 == estimators.size() ? " and "
                                                     : ", ") +
            info(estimators[e]).label + " (" + info(estimators[e]).colour_name + ")";
  return text;
}

}  // namespace hinfmc::reports::detail
