#pragma once
// Every read of a campaign database: the one place that knows the SELECTs. Commands,
// the summary, export, regress, merge and the report read through it.
//
// Thread safety: a ResultReader is used from one thread at a time.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hinfmc/engine/block_plan.hpp"
#include "hinfmc/store/result_database.hpp"
#include "hinfmc/store/result_store.hpp"
#include "hinfmc/vocabulary/campaign_summary.hpp"
#include "hinfmc/vocabulary/series.hpp"
#include "hinfmc/vocabulary/trial_rows.hpp"

namespace hinfmc::study {

class ResultReader {
 public:
  /// Whether opening checks the database's integrity (store/integrity.hpp): always, except
  /// in the process that has just written the campaign under its lock (run, merge and
  /// reproduce summarizing and reporting what they wrote, or verified when they resumed).
  enum class Integrity { Verify, WrittenHere };
  /// Opens DIR/results.sqlite read-only; InputError for a missing, foreign or corrupt file
  /// and for one that fails its integrity check.
  static ResultReader open_directory(const std::string& dir,
                                     Integrity integrity = Integrity::Verify);
  /// Reads through a connection owned elsewhere (e.g. the store being resumed).
  explicit ResultReader(Database& db) : db_(&db) {}

  /// The database file's path (for messages).
  const std::string& path() const { return db_->path(); }
  /// The campaign row; InputError when its design_json is not the list hinfmc stores.
  CampaignRecord campaign() const;
  /// The estimators the campaign was configured with, in its order.
  std::vector<vocabulary::EstimatorId> estimators() const;
  /// The stored plant × scenario cases, ordered by plant, then scenario.
  std::vector<vocabulary::Case> cases() const;
  /// Trial indices with rows present (each with all its cases: blocks and interrupted
  /// blocks commit whole trial indices only).
  TrialRanges completed_trials() const;
  std::int64_t trials_stored() const;
  std::int64_t failed_trials() const;
  std::vector<vocabulary::FailureReason> failure_reasons() const;
  /// Per case and estimator (in the order given), the trials in which it diverged.
  /// Per case: the trials that ran, how many lie inside the certified set, the largest
  /// uncertainty norm (L_φ is left 0: the design knows it).
  std::vector<vocabulary::CoverageCount> coverage(const std::vector<vocabulary::Case>& cases) const;
  /// metric_values() over the trials that are (or are not) inside the certified set.
  std::vector<double> metric_values_by_coverage(const vocabulary::Case& where,
                                                vocabulary::EstimatorId estimator, int state,
                                                vocabulary::MetricId metric, bool covered) const;
  std::vector<vocabulary::DivergenceCount> divergence_counts(
      const std::vector<vocabulary::Case>& cases,
      const std::vector<vocabulary::EstimatorId>& estimators) const;

  /// The defined values of one metric of one estimator and state, in trial order.
  std::vector<double> metric_values(const vocabulary::Case& where,
                                    vocabulary::EstimatorId estimator, int state,
                                    vocabulary::MetricId metric) const;
  /// One metric row of a case with its trial's coverage (case_metrics()).
  struct CaseMetricRow {
    vocabulary::EstimatorId estimator;
    int state = 1;
    std::int64_t trial = 0;
    bool covered = false;
    bool diverged = false;
    vocabulary::PerMetric<double> values;  ///< NaN: undefined (stored NULL)
  };
  /// Every metric row of one case, ordered by estimator name, state and trial: the summary's
  /// one query per case. metric_values(), metric_values_by_coverage() and paired_values() are
  /// these rows filtered.
  std::vector<CaseMetricRow> case_metrics(const vocabulary::Case& where) const;
  /// One metric of two estimators on the same trials, in trial order (NaN where undefined).
  std::pair<std::vector<double>, std::vector<double>> paired_values(
      const vocabulary::Case& where, vocabulary::EstimatorId a, vocabulary::EstimatorId b,
      int state, vocabulary::MetricId metric) const;

  /// The export rows in canonical order (trial, plant, scenario, estimator name, state); a
  /// failed trial is one row without an estimator.
  std::vector<vocabulary::TrialRow> export_rows() const;
  /// The metric rows of the trials with index < `end_trial` (failed trials have none), in
  /// the same order.
  std::vector<vocabulary::TrialRow> metric_rows(std::int64_t end_trial) const;
  /// The metric rows of one trial index.
  std::vector<vocabulary::TrialRow> trial_metric_rows(std::int64_t trial) const;
  /// The stored series of the representative trials, one per case that has one.
  std::vector<vocabulary::RepresentativeTrial> representative_series() const;

 private:
  ResultReader(std::unique_ptr<Database> owned) : owned_(std::move(owned)), db_(owned_.get()) {}
  /// `value` when it obeys the name rule (vocabulary/name_rule.hpp); else InputError naming the
  /// database and `column`: a name is checked where it is read, before any figure script,
  /// file name or HTML page sees it.
  std::string stored_name(const std::string& value, const char* column) const;
  /// The case in columns 0..3 of `s` (plant, scenario, measurement, sweep_point), its names
  /// checked by stored_name.
  vocabulary::Case stored_case(const Statement& s) const;
  std::vector<vocabulary::TrialRow> rows(const std::string& where, bool with_failed,
                                         std::int64_t bound) const;
  std::shared_ptr<Database> owned_;
  Database* db_;
};

}  // namespace hinfmc::study
