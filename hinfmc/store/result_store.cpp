#include "hinfmc/store/result_store.hpp"

#include <algorithm>
#include <limits>

#include "hinfmc/store/integrity.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"
#include "hinfmc/vocabulary/metric_table.hpp"

namespace hinfmc::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// "INSERT INTO table VALUES (?, ?, ...)" with `columns` placeholders.
std::string insert_sql(const std::string& table, std::size_t columns) {
  std::string sql = "INSERT INTO " + table + " VALUES (";
  for (std::size_t i = 0; i < columns; ++i) sql += i ? ", ?" : "?";
  return sql + ")";
}

}  // namespace

ResultStore::ResultStore(std::unique_ptr<Database> db) : db_(std::move(db)) {}

ResultStore ResultStore::create(const std::string& path, const CampaignRecord& c) {
  auto db = create_results_database(path);
  db->exec("BEGIN IMMEDIATE");
  Statement insert(*db,
                   "INSERT INTO campaign (id, name, seed, trials, shard_index, shard_count, "
                   "first_trial, end_trial, config_json, config_source, config_text, version, "
                   "started_at, design_json) VALUES (1, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.bind(1, c.name);
  insert.bind(2, static_cast<std::int64_t>(c.seed));
  insert.bind(3, c.trials);
  insert.bind(4, c.shard_index);
  insert.bind(5, c.shard_count);
  insert.bind(6, c.first_trial);
  insert.bind(7, c.end_trial);
  insert.bind(8, c.config_json);
  insert.bind(9, c.config_source);
  insert.bind(10, c.config_text);
  insert.bind(11, c.version);
  insert.bind(12, c.started_at);
  insert.bind(13, c.design_json);
  insert.step();
  record_campaign_checksum(*db);
  db->exec("COMMIT");
  return ResultStore(std::move(db));
}

ResultStore ResultStore::open_existing(const std::string& path) {
  auto db = open_results_writable(path);
  verify_integrity(*db);
  return ResultStore(std::move(db));
}

void ResultStore::write_block(const std::vector<TrialRecord>& records) {
  db_->exec("BEGIN IMMEDIATE");
  try {
    Statement trial(*db_, insert_sql("trials", 13).c_str());
    Statement metric(*db_, insert_sql("metrics", 9 + vocabulary::kMetricCount).c_str());
    // An earlier build's database holds fewer series columns: those of the estimators it
    // knew, the only ones its campaign runs (the others' values are NaN here).
    const std::size_t width = stored_series_width(*db_);
    Statement series(*db_, insert_sql("series", 6 + width).c_str());
    for (const TrialRecord& r : records) {
      for (std::size_t k = 0; k < r.series.size(); ++k) {
        series.bind(1, r.plant);
        series.bind(2, r.scenario);
        series.bind(3, r.measurement);
        series.bind(4, r.sweep_point);
        series.bind(5, r.trial);
        series.bind(6, static_cast<std::int64_t>(k));
        for (std::size_t c = 0; c < width; ++c)
          series.bind(static_cast<int>(7 + c), r.series[k][c]);
        series.step();
        series.reset();
      }
      int column = 1;
      trial.bind(column++, r.trial);
      trial.bind(column++, r.plant);
      trial.bind(column++, r.scenario);
      trial.bind(column++, r.measurement);
      trial.bind(column++, r.sweep_point);
      trial.bind(column++, r.failed ? kNaN : r.result.payload);
      trial.bind(column++, r.failed ? kNaN : r.result.delta_a_norm);
      trial.bind(column++, r.failed ? kNaN : r.result.uncertainty_norm);
      if (r.failed)
        trial.bind_null(column++);
      else
        trial.bind(column++, static_cast<std::int64_t>(r.result.covered));
      trial.bind(column++, std::string(r.failed ? "failed" : "ok"));
      trial.bind(column++, r.reason);
      trial.bind(column++, r.wall_seconds);
      trial.bind(column++, r.failed ? kNaN : r.result.l2_gain);
      trial.step();
      trial.reset();
      if (r.failed) continue;
      for (const EstimatorOutcome& outcome : r.result.outcomes) {
        for (int state = 0; state < sim::kStates; ++state) {
          int at = 1;
          metric.bind(at++, r.trial);
          metric.bind(at++, r.plant);
          metric.bind(at++, r.scenario);
          metric.bind(at++, r.measurement);
          metric.bind(at++, r.sweep_point);
          metric.bind(at++, std::string(vocabulary::info(outcome.estimator).name));
          metric.bind(at++, static_cast<std::int64_t>(state + 1));
          for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
            metric.bind(at++, outcome.metrics[m.id][static_cast<std::size_t>(state)]);
          metric.bind(at++, static_cast<std::int64_t>(outcome.diverged));
          metric.bind(at++, outcome.diverged ? outcome.diverged_at : kNaN);
          metric.step();
          metric.reset();
        }
      }
    }
    // Each trial index's checksums, from its rows as they now stand (store/integrity.hpp).
    std::vector<std::int64_t> trials, with_series;
    for (const TrialRecord& r : records) {
      trials.push_back(r.trial);
      if (!r.series.empty()) with_series.push_back(r.trial);
    }
    std::sort(trials.begin(), trials.end());
    trials.erase(std::unique(trials.begin(), trials.end()), trials.end());
    record_trial_checksums(*db_, trials, with_series);
    db_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_->handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void ResultStore::append_from(const std::string& path) {
  {
    // A shard written before the estimators at the vocabulary's end existed holds fewer
    // series columns, and its checksums are over those: it merges only into its like.
    const std::unique_ptr<Database> shard = open_results_read_only(path);
    if (stored_series_width(*shard) != stored_series_width(*db_))
      throw InputError(path +
                       ": written by an hinfmc with fewer estimators (its series table "
                       "has fewer columns); merge its shards with that build");
  }
  Statement attach(*db_, "ATTACH DATABASE ? AS shard");
  attach.bind(1, path);
  attach.step();
  db_->exec("BEGIN");
  try {
    db_->exec(
        "INSERT INTO trials SELECT * FROM shard.trials; "
        "INSERT INTO metrics SELECT * FROM shard.metrics; "
        "INSERT INTO series SELECT * FROM shard.series;");
    copy_trial_checksums(*db_, "shard");
    db_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_->handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_exec(db_->handle(), "DETACH DATABASE shard", nullptr, nullptr, nullptr);
    throw;
  }
  db_->exec("DETACH DATABASE shard");
}

void ResultStore::build_indexes() {
  // The summary and the report read per cell (plant, scenario, measurement, sweep point,
  // estimator, state): without these indexes every such query scans the whole table, which
  // is quadratic in the cases (a 900-point sweep's report took 108 s instead of 5 s). Built
  // once at the end (or at an interruption), so the inserts of the run do not maintain them.
  db_->exec(
      "CREATE INDEX IF NOT EXISTS metrics_by_cell ON metrics (plant, scenario, measurement, "
      "sweep_point, estimator, state); CREATE INDEX IF NOT EXISTS trials_by_case ON trials "
      "(plant, scenario, measurement, sweep_point);");
}

void ResultStore::set_finished(const std::string& finished_at) {
  build_indexes();
  update_campaign("finished_at", finished_at);
}

void ResultStore::set_design(const std::string& design_json) {
  update_campaign("design_json", design_json);
}

void ResultStore::update_campaign(const char* column, const std::string& value) {
  db_->exec("BEGIN IMMEDIATE");
  try {
    Statement s(*db_, ("UPDATE campaign SET " + std::string(column) + " = ? WHERE id = 1").c_str());
    s.bind(1, value);
    s.step();
    record_campaign_checksum(*db_);
    db_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_->handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

}  // namespace hinfmc::study
