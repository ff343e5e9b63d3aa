#pragma once
// The typed summary of a campaign: what study/ computes from the stored rows and reports/
// prints, and what summary.json holds (to_json). Every statistic of a cell is a
// statistics::Summary or statistics::PairedComparison; an undefined value is NaN (null in
// JSON).
//
//   campaign   provenance: name, seed, trial counts, shard, version, times, configuration
//   design[]   per Φ gain and measurement: formulation, γ, certified, L_φ
//   groups[]   per (plant, scenario, measurement, estimator, state, metric): descriptive statistics
//   over
//              the trials where the metric is defined (not diverged)
//   paired[]   per (plant, scenario, measurement, estimator vs reference, state, metric): the
//   paired
//              comparison on the same trials; the campaign's first estimator is compared
//              with each of the others
//   failures   failed trials with reasons; diverged runs per estimator
//   coverage[] per case: trials inside the certified uncertainty set
//   coverage_split[] the headline metric over covered and over uncovered trials
//
// Thread safety: plain values.
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "hinfmc/statistics/statistics.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"
#include "hinfmc/vocabulary/metric_table.hpp"

namespace hinfmc::vocabulary {

using OrderedJson = nlohmann::ordered_json;

/// One plant × scenario × measurement configuration of a campaign.
struct Case {
  std::string plant, scenario;
  std::string measurement = "full";  ///< "full" (C = I) or "angles" (C picks θ1, θ2)
  /// The sweep point (0..N−1) of a sweep campaign; kNoSweep in a plain campaign.
  std::int64_t sweep_point = kNoSweep;
  static constexpr std::int64_t kNoSweep = -1;
  bool operator==(const Case& other) const {
    return plant == other.plant && scenario == other.scenario && measurement == other.measurement &&
           sweep_point == other.sweep_point;
  }
  /// "nlpv/paper-1/angles" (with "/point-3" in a sweep): names the case in messages and
  /// file names.
  std::string label() const {
    return plant + "/" + scenario + "/" + measurement +
           (sweep_point == kNoSweep ? "" : "/point-" + std::to_string(sweep_point));
  }
  /// The same case at another sweep point (kNoSweep: the point-free part of the case).
  Case at_point(std::int64_t point) const {
    Case c = *this;
    c.sweep_point = point;
    return c;
  }
};

struct CampaignInfo {
  std::string name;
  std::uint64_t seed = 0;
  std::int64_t trials = 0;
  std::int64_t shard_index = 0, shard_count = 1;
  std::int64_t first_trial = 0, end_trial = 0;  ///< the stored index range [first, end)
  std::int64_t trials_stored = 0;
  std::string version, started_at;
  std::string finished_at;  ///< empty while unfinished
  std::string config_source;
  OrderedJson config;                   ///< the effective configuration
  std::vector<EstimatorId> estimators;  ///< the estimators the campaign ran, in its order
  /// δ of every verdict ([metrics] margin; 0.05 for a campaign stored without it).
  double margin = 0.05;
};

struct DesignInfo {
  double phi_gain = 0;
  std::string formulation;
  double gamma = 0;  ///< NaN when not certified
  bool certified = false;
  /// The case a calibrated design belongs to; empty for a design shared by every case.
  std::string plant, scenario;
  std::string measurement = "full";           ///< the C the gains are certified for
  double L_phi = 0;                           ///< the ‖ΔA‖₂ bound the design is for
  std::int64_t sweep_point = Case::kNoSweep;  ///< the sweep point the design belongs to
  /// The bound on the discrete current-form error map of the observer that runs; < 1 is
  /// its certificate (model/design.hpp). NaN when the design has none recorded.
  double current_form_bound = std::numeric_limits<double>::quiet_NaN();
  /// Whether L_φ enters the LMI: the paper formulation certifies ‖ΔA‖₂ <= L_φ; the
  /// bounded-real one takes ΔA·x as a disturbance, and its L_φ is only declared.
  bool certifies_L_phi() const { return formulation == "paper"; }
};

/// A swept configuration key: its values are the points' coordinates on this axis.
struct SweepAxis {
  std::string key;               ///< "uncertainty.payload_max", "scenario.torque-1.dt", ...
  std::string scale = "linear";  ///< "linear" or "log": how curves place the values
};

struct SweepPoint {
  std::int64_t index = 0;
  std::vector<double> values;  ///< one per axis
  /// Why the point has no certified H∞ design (its trials are stored as failed); empty
  /// when it has one or needs none.
  std::string infeasible;
};

/// Where the ranking of two estimators flips along a 1-D sweep (the paired mean difference
/// of the headline metric changes sign between two adjacent points).
struct Crossover {
  Case where;                        ///< sweep_point is kNoSweep: the curve spans the points
  EstimatorId estimator, reference;  ///< the pair's a − b
  int state = 1;
  double at = 0;  ///< the swept value where the interpolated difference is zero
  /// The nearest swept values below and above `at` where the 95 % CI of the paired
  /// difference excludes zero (the ranking is established there): the flip lies in between.
  /// An end without one is the sweep's end, marked open.
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
  /// Which estimator is better (lower) below and above the crossover.
  EstimatorId better_below, better_above;
};

struct SweepInfo {
  std::vector<SweepAxis> axes;  ///< one or two; empty for a plain campaign
  std::vector<SweepPoint> points;
  std::vector<Crossover> crossovers;
  bool active() const { return !axes.empty(); }
};

/// Per case: how many trials lie inside the uncertainty set the design certified
/// (‖A_i(trial) − A_i(nominal)‖₂ + ‖ΔA₀‖₂ <= L_φ on the nlpv plant; never on the multibody
/// plant, whose structure differs from the model: no Φ = a·sin x, nonlinear arm dynamics).
struct CoverageCount {
  Case where;
  std::int64_t trials = 0, covered = 0;
  double L_phi = 0;
  /// The set is certified when L_φ enters the case's LMI (DesignInfo::certifies_L_phi()),
  /// else only declared (bounded-real, or no H∞ design).
  bool certified_set = false;
  /// The case's running observer's current-form bound (NaN without an H∞ design).
  double current_form_bound = std::numeric_limits<double>::quiet_NaN();
  double max_uncertainty = 0;  ///< the largest ‖A_i(trial) − A_i(nominal)‖₂ + ‖ΔA₀‖₂ seen
};

struct GroupCell {
  Case where;
  EstimatorId estimator;
  int state = 1;  ///< 1..4
  MetricId metric;
  statistics::Summary stats;  ///< over the finite values
  /// Trials whose value is +∞ (convergence time "never": censored at the horizon), not in
  /// `stats`.
  std::int64_t infinite = 0;
  /// The median over every trial with the censored ones ranked last (the survival-style
  /// median of a quantity censored at the horizon): +∞ when half or more are censored; equal
  /// to stats.median when none is.
  double survival_median = std::numeric_limits<double>::quiet_NaN();
};

struct PairedCell {
  Case where;
  EstimatorId estimator;  ///< a in a − b
  EstimatorId reference;  ///< b
  int state = 1;
  MetricId metric;
  statistics::PairedComparison comparison;
  /// The Wilcoxon p-value after Holm's step-down adjustment over the family of the case's
  /// headline comparisons (every estimator pair × state of one plant × scenario ×
  /// measurement); NaN for the other metrics and where the test is undefined.
  double holm_p = std::numeric_limits<double>::quiet_NaN();
  /// The headline metric only: the paired ratio estimator/reference with its CI and TOST
  /// against the campaign's margin, and the verdict of the estimator against the reference
  /// (statistics::margin_verdict at α = kVerdictAlpha; an estimator that diverged in any
  /// trial of the case, where the other did not, is Worse on every state).
  statistics::RatioComparison ratio{};
  statistics::MarginVerdict verdict = statistics::MarginVerdict::Undefined;
};

/// The family-wise significance level of every verdict.
inline constexpr double kVerdictAlpha = 0.05;

/// "better", "worse", "equivalent", "inconclusive" or "undefined".
const char* to_string(statistics::MarginVerdict verdict);

struct FailureReason {
  Case where;
  std::string reason;
  std::int64_t count = 0;
  std::int64_t first_trial = 0;
};

struct DivergenceCount {
  Case where;
  EstimatorId estimator;
  std::int64_t trials = 0;
};

/// The headline metric of one estimator and state split by the trials' coverage (only for
/// a case with trials on both sides of the certificate).
struct CoverageSplit {
  Case where;
  EstimatorId estimator;
  int state = 1;
  statistics::Summary covered, not_covered;
};

struct CampaignSummary {
  CampaignInfo campaign;
  std::vector<DesignInfo> design;
  std::vector<GroupCell> groups;
  std::vector<PairedCell> paired;
  std::int64_t failed_trials = 0;
  std::vector<FailureReason> failure_reasons;
  std::vector<DivergenceCount> diverged;
  std::vector<CoverageCount> coverage;
  std::vector<CoverageSplit> coverage_split;
  SweepInfo sweep;  ///< the sweep's axes, points and crossovers (a sweep campaign only)

  /// The plant × scenario cases in the order the groups list them.
  std::vector<Case> cases() const;
  /// The cases without their sweep point (a sweep's curves), in the same order.
  std::vector<Case> sweep_curves() const;
  /// The cell, or nullptr when the summary has none.
  const GroupCell* group(const Case& where, EstimatorId estimator, int state,
                         MetricId metric) const;
  const PairedCell* pair(const Case& where, EstimatorId estimator, EstimatorId reference, int state,
                         MetricId metric) const;
  /// The (estimator, reference) pairs compared, in the campaign's order.
  std::vector<std::pair<EstimatorId, EstimatorId>> comparisons() const;
};

/// Logarithmic look-ups of a summary's cells (CampaignSummary::group and pair scan the lists,
/// which is quadratic over a sweep's many points). Built once; read from any thread. Holds
/// pointers into `summary`, which must outlive it unchanged.
class SummaryIndex {
 public:
  explicit SummaryIndex(const CampaignSummary& summary);
  const GroupCell* group(const Case& where, EstimatorId estimator, int state,
                         MetricId metric) const;
  const PairedCell* pair(const Case& where, EstimatorId estimator, EstimatorId reference, int state,
                         MetricId metric) const;

 private:
  using Key = std::tuple<std::string, std::string, std::string, std::int64_t, int, int, int, int>;
  std::map<Key, const GroupCell*> groups_;
  std::map<Key, const PairedCell*> pairs_;
};

/// The comparisons a campaign of these estimators makes: the first against each other one,
/// then, when the baseline (kBaselineEstimator) runs and is not first, each of the others
/// against the baseline.
std::vector<std::pair<EstimatorId, EstimatorId>> comparisons_of(
    const std::vector<EstimatorId>& estimators);

/// summary.json: {"campaign": {...}, "design": [...], "groups": [...], "paired": [...],
/// "failures": {...}} with undefined numbers as null.
OrderedJson to_json(const CampaignSummary& summary);

}  // namespace hinfmc::vocabulary
