#pragma once
// The campaign database, DIR/results.sqlite (SQLite). Schema (version 1):
//
//   campaign(id = 1, name, seed, trials, shard_index, shard_count, first_trial, end_trial,
//            config_json, config_source, config_text, version, started_at, finished_at,
//            design_json)
//   trials(trial, plant, scenario, payload, delta_a_norm, status, reason, wall_seconds,
//          l2_gain; PRIMARY KEY (trial, plant, scenario))
//   metrics(trial, plant, scenario, estimator, state, rmse, nrmse, r2, diverged,
//           diverged_at; PRIMARY KEY (trial, plant, scenario, estimator, state))
//   series(plant, scenario, trial, k, t, x1..x4, hinf_x1..4, ekf_x1..4) — the time series
//          of the representative trial (trial index 0) of each plant and scenario, for the
//          report's time-series figure; written with trial 0's block
//
// PRAGMA application_id marks the file as hinfmc's, so a foreign SQLite file is refused
// rather than written into. Trials are written a block per transaction: a killed run loses
// at most the block in flight, and a block is either wholly present or absent.
//
// Thread safety: a ResultStore is used from one thread (the runner's committing thread).
#include <sqlite3.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "study/errors.hpp"
#include "study/trial.hpp"

namespace hinfmc::study {

/// One row of `trials` with its metrics: a trial index on one plant and scenario.
struct TrialRecord {
  std::int64_t trial = 0;
  std::string plant, scenario;
  bool failed = false;
  std::string reason;  ///< why it failed (empty when it did not)
  double wall_seconds = 0;
  TrialResult result;  ///< meaningful unless failed
  /// Samples (t, x1..x4, H∞ x1..x4, EKF x1..x4) when this is the representative trial.
  std::vector<std::array<double, 13>> series;
};

/// The campaign row.
struct CampaignRecord {
  std::string name;
  std::uint64_t seed = 0;
  std::int64_t trials = 0;
  std::int64_t shard_index = 0, shard_count = 1;
  std::int64_t first_trial = 0, end_trial = 0;  ///< this database's index range [first, end)
  std::string config_json;    ///< canonical effective configuration (compared on resume)
  std::string config_source;  ///< file path or "built-in default"
  std::string config_text;    ///< the file's text
  std::string version;
  std::string started_at, finished_at;
  std::string design_json;  ///< the certified synthesis results, per design
};

/// RAII wrapper of one sqlite3 connection.
class Database {
 public:
  Database(const std::string& path, int flags);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  sqlite3* handle() const { return db_; }
  void exec(const std::string& sql);
  const std::string& path() const { return path_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

/// A prepared statement, finalized on scope exit. SQLite errors become exceptions naming the
/// database; NaN binds as NULL and NULL reads as NaN.
class Statement {
 public:
  Statement(Database& db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db.handle(), sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw InputError(db.path() + ": " + sqlite3_errmsg(db.handle()));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  void bind(int i, double v) {
    if (std::isfinite(v))
      sqlite3_bind_double(stmt_, i, v);
    else
      sqlite3_bind_null(stmt_, i);
  }
  void bind(int i, std::int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  void bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  }
  /// Steps once; true when a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(db_.path() + ": " + sqlite3_errmsg(db_.handle()));
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  double real(int i) const {
    return sqlite3_column_type(stmt_, i) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                        : sqlite3_column_double(stmt_, i);
  }
  std::int64_t integer(int i) const { return sqlite3_column_int64(stmt_, i); }
  std::string text(int i) const {
    const unsigned char* t = sqlite3_column_text(stmt_, i);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

class ResultStore {
 public:
  /// Creates a new database (the file must not exist). InputError when it cannot.
  static ResultStore create(const std::string& path, const CampaignRecord& campaign);
  /// Opens an existing hinfmc database for writing more trials. InputError (and the file
  /// untouched) when it is missing, not an SQLite file, foreign, corrupt, or of another schema.
  static ResultStore open_existing(const std::string& path);

  CampaignRecord campaign() const;
  /// Trial indices with rows present (whole blocks only, see the header comment).
  std::set<std::int64_t> completed_trials() const;
  void write_block(const std::vector<TrialRecord>& records);
  void set_finished(const std::string& finished_at);
  void set_design(const std::string& design_json);
  Database& database() { return *db_; }

 private:
  explicit ResultStore(std::unique_ptr<Database> db);
  std::unique_ptr<Database> db_;
};

/// Read-only view of a campaign database for export, statistics, reports and merge.
/// InputError (naming the path) for a missing, foreign or corrupt file.
std::unique_ptr<Database> open_results_read_only(const std::string& path);

/// DIR/results.sqlite: the campaign database of an output directory.
std::string results_database_path(const std::string& dir);
CampaignRecord read_campaign(Database& db);

/// Current UTC time, ISO 8601.
std::string utc_now();

}  // namespace hinfmc::study
