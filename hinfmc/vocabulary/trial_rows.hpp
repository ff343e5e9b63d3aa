#pragma once
// One stored result row: one trial of one plant and scenario, for one estimator and state —
// what `hinfmc export` prints (with the trial's status and sampled uncertainty), what
// `hinfmc regress` compares and what the report's per-trial figures draw. A failed trial is
// one row without an estimator.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/estimator_table.hpp"
#include "hinfmc/vocabulary/metric_table.hpp"

namespace hinfmc::vocabulary {

struct TrialRow {
  std::int64_t trial = 0;
  std::string plant, scenario;
  std::string measurement = "full";
  std::int64_t sweep_point = -1;         ///< the sweep point, -1 in a plain campaign
  std::string status;                    ///< "ok" or "failed"
  double payload = 0, delta_a_norm = 0;  ///< the trial's sampled uncertainty (kg, ‖ΔA₀‖₂)
  /// max_i ‖A_i(trial) − A_i(nominal)‖₂ + ‖ΔA₀‖₂: what the certificate's L_φ must cover.
  double uncertainty_norm = 0;
  std::int64_t covered = 0;  ///< 1 when the trial lies inside the set the design certified
  double l2_gain = 0;  ///< empirical L2 gain of the H∞ observer, NaN unless it ran and x̂₀ = x₀
  std::optional<EstimatorId> estimator;  ///< absent for a failed trial
  std::int64_t state = 0;                ///< 1..4; 0 for a failed trial
  PerMetric<double> values{};            ///< NaN where undefined (diverged)
  std::int64_t diverged = 0;
  double diverged_at = 0;  ///< s; NaN unless diverged

  double value(MetricId metric) const { return values[index_of(metric)]; }
  /// "trial 3 nlpv/paper-1/full hinf x2": names the row in messages.
  std::string label() const;
};

/// The export's columns, in order: trial, plant, scenario, measurement, status, payload,
/// delta_a_norm, uncertainty_norm, covered, l2_gain, estimator, state, then every metric,
/// then diverged, diverged_at. A sweep campaign's export starts with a sweep_point column;
/// without it, each point's lines are those of the plain campaign at that point.
std::string csv_header(bool swept = false);
/// One CSV line (no newline): numbers with 17 significant digits ("nan" when undefined).
std::string csv_line(const TrialRow& row, bool swept = false);
/// The whole export: the header, then one line per row, each ending in a newline; swept when
/// the rows carry sweep points.
std::string to_csv(const std::vector<TrialRow>& rows);

}  // namespace hinfmc::vocabulary
