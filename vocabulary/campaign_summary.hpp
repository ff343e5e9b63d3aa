#pragma once
// The typed summary of a campaign: what study/ computes from the stored rows and reports/
// prints, and what summary.json holds (to_json). Every statistic of a cell is a
// statistics::Summary or statistics::PairedComparison; an undefined value is NaN (null in
// JSON).
//
//   campaign   provenance: name, seed, trial counts, shard, version, times, configuration
//   design[]   per Φ gain: formulation, γ, certified
//   groups[]   per (plant, scenario, estimator, state, metric): descriptive statistics over
//              the trials where the metric is defined (not diverged)
//   paired[]   per (plant, scenario, estimator vs reference, state, metric): the paired
//              comparison on the same trials; the campaign's first estimator is compared
//              with each of the others
//   failures   failed trials with reasons; diverged runs per estimator
//
// Thread safety: plain values.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "statistics/statistics.hpp"
#include "vocabulary/estimators.hpp"
#include "vocabulary/metrics.hpp"

namespace hinfmc::vocabulary {

using OrderedJson = nlohmann::ordered_json;

/// One plant × scenario of a campaign.
struct Case {
  std::string plant, scenario;
  bool operator==(const Case& other) const {
    return plant == other.plant && scenario == other.scenario;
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
};

struct DesignInfo {
  double phi_gain = 0;
  std::string formulation;
  double gamma = 0;  ///< NaN when not certified
  bool certified = false;
  /// The case a calibrated design belongs to; empty for a design shared by every case.
  std::string plant, scenario;
};

struct GroupCell {
  Case where;
  EstimatorId estimator;
  int state = 1;  ///< 1..4
  MetricId metric;
  statistics::Summary stats;
};

struct PairedCell {
  Case where;
  EstimatorId estimator;  ///< a in a − b
  EstimatorId reference;  ///< b
  int state = 1;
  MetricId metric;
  statistics::PairedComparison comparison;
};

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

struct CampaignSummary {
  CampaignInfo campaign;
  std::vector<DesignInfo> design;
  std::vector<GroupCell> groups;
  std::vector<PairedCell> paired;
  std::int64_t failed_trials = 0;
  std::vector<FailureReason> failure_reasons;
  std::vector<DivergenceCount> diverged;

  /// The plant × scenario cases in the order the groups list them.
  std::vector<Case> cases() const;
  /// The cell, or nullptr when the summary has none.
  const GroupCell* group(const Case& where, EstimatorId estimator, int state,
                         MetricId metric) const;
  const PairedCell* pair(const Case& where, EstimatorId estimator, EstimatorId reference, int state,
                         MetricId metric) const;
  /// The (estimator, reference) pairs compared, in the campaign's order.
  std::vector<std::pair<EstimatorId, EstimatorId>> comparisons() const;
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
