#include "hinfmc/estimators/calibration_settings.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

namespace {

/// The ratio of a log axis's outer step on one side (10 for a one-point grid).
double outer_ratio(const std::vector<double>& values, bool up) {
  const std::size_t n = values.size();
  double ratio = 10;
  if (n >= 2 && up && values[n - 2] > 0) ratio = values[n - 1] / values[n - 2];
  if (n >= 2 && !up && values[0] > 0) ratio = values[1] / values[0];
  return ratio > 1 ? ratio : 10;
}

}  // namespace

int TuningAxis::steps_beyond(double value, bool up) const {
  if (values.empty()) return 0;
  const double outer = up ? values.back() : values.front();
  if (up ? value <= outer : value >= outer) return 0;
  double steps;
  if (step == Step::LogDistanceToOne)
    steps = up ? std::log2((1 - outer) / (1 - value)) : std::log2(outer / value);
  else if (!(outer > 0) || !(value > 0))
    steps = up ? std::log10(value) + 1 : 0;  // from a top of 0: 1, 10, 100, …
  else
    steps = std::log(up ? value / outer : outer / value) / std::log(outer_ratio(values, up));
  return std::max(1, static_cast<int>(std::lround(steps)));
}

int TuningAxis::index_of(double value) const {
  const int n = static_cast<int>(values.size());
  if (n == 0) return 0;
  if (value > values.back()) return n - 1 + steps_beyond(value, true);
  if (value < values.front()) return -steps_beyond(value, false);
  const auto nearest = std::min_element(values.begin(), values.end(), [&](double a, double b) {
    return std::abs(a - value) < std::abs(b - value);
  });
  return static_cast<int>(nearest - values.begin());
}

double TuningAxis::value_at(int index) const {
  const int n = static_cast<int>(values.size());
  double value;
  if (n > 0 && index >= 0 && index < n) {
    value = values[static_cast<std::size_t>(index)];
  } else {
    const bool up = n == 0 || index >= n;
    const double outer = n == 0 ? 1 : up ? values.back() : values.front();
    const int k = n == 0 ? index : up ? index - (n - 1) : -index;
    if (step == Step::LogDistanceToOne)
      value = up ? 1 - (1 - outer) * std::pow(0.5, k) : outer * std::pow(0.5, k);
    else if (up && !(outer > 0))
      value = std::pow(10.0, k - 1);
    else
      value = up ? outer * std::pow(outer_ratio(values, up), k)
                 : outer / std::pow(outer_ratio(values, up), k);
  }
  return std::clamp(value, lowest, highest);
}

std::optional<double> TuningAxis::beyond(double edge, bool up) const {
  if (up ? edge >= highest : edge <= lowest) return std::nullopt;
  const double next = value_at(index_of(edge) + (up ? 1 : -1));
  if (next == edge) return std::nullopt;
  return next;
}

std::vector<double> CalibrationSettings::q_grid() const {
  std::vector<double> grid;
  for (int i = 0; i < q_points; ++i)
    grid.push_back(q_points == 1 ? q_min
                                 : q_min * std::pow(q_max / q_min, double(i) / (q_points - 1)));
  return grid;
}

void CalibrationSettings::validate() const {
  if (trials < 1 || trials > 10000)
    throw InvalidSetting("trials", std::to_string(trials), "1 <= trials <= 10000");
  require_setting(from >= 0 && std::isfinite(from), "from", from, "a time >= 0 s");
  // q_d is a per-sample state variance: below 1e-30 it is nothing next to the rounding of a
  // covariance of order 1, above 1e10 a state no divergence threshold lets live; in between
  // the log grid q_min (q_max/q_min)^(i/(n-1)) stays finite.
  require_setting(q_min >= kMinTunedQ && q_min <= kMaxTunedQ, "q_min", q_min,
                  "a variance within [1e-30, 1e10] (the log-spaced grid must stay finite)");
  require_setting(q_max >= q_min && q_max <= kMaxTunedQ, "q_max", q_max,
                  "q_min <= q_max <= 1e10 (the log-spaced grid must stay finite)");
  if (q_points < 1 || q_points > 200)
    throw InvalidSetting("q_points", std::to_string(q_points), "1 <= q_points <= 200");
}

}  // namespace hinfmc::study
