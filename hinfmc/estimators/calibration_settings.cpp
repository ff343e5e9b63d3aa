#include "hinfmc/estimators/calibration_settings.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

std::optional<double> TuningAxis::beyond(double edge, bool up) const {
  if (up ? edge >= highest : edge <= lowest) return std::nullopt;
  double next;
  if (step == Step::LogDistanceToOne) {
    next = up ? 1 - (1 - edge) / 2 : edge / 2;
  } else {
    const std::size_t n = values.size();
    double ratio = 10;
    if (n >= 2 && up && values[n - 2] > 0) ratio = values[n - 1] / values[n - 2];
    if (n >= 2 && !up && values[0] > 0) ratio = values[1] / values[0];
    if (!(ratio > 1)) ratio = 10;
    next = up ? (edge > 0 ? edge * ratio : 1) : edge / ratio;
  }
  return std::clamp(next, lowest, highest);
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
