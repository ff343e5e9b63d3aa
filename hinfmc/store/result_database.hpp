#pragma once
// The campaign database file, DIR/results.sqlite (SQLite): the connection, its schema and
// the checks that a file is an intact hinfmc database. The schema's result columns come
// from the vocabulary (vocabulary/metric_table.hpp, vocabulary/series.hpp), so a metric or an
// estimator added there is a column here. Schema (version 4):
//
//   campaign(id = 1, name, seed, trials, shard_index, shard_count, first_trial, end_trial,
//            config_json, config_source, config_text, version, started_at, finished_at,
//            design_json, checksum)
//   trials(trial, plant, scenario, measurement, sweep_point, payload, delta_a_norm,
//          uncertainty_norm, covered, status, reason, wall_seconds, l2_gain;
//          PRIMARY KEY (trial, plant, scenario, measurement, sweep_point))
//   metrics(trial, plant, scenario, measurement, sweep_point, estimator, state,
//           <every metric>, diverged, diverged_at; PRIMARY KEY (trial, ..., estimator, state))
//   series(plant, scenario, measurement, sweep_point, trial, k, <the series columns>) — the
//          time series of the representative trial (trial index 0) of each case, for the
//          report's time-series figure; written with trial 0's block
//   trial_checksums(trial, <rows and checksum per result table>) and campaign.checksum:
//          the database's proof of its integrity (store/integrity.hpp)
//
// PRAGMA application_id marks the file as hinfmc's, so a foreign SQLite file is refused
// rather than written into.
//
// Thread safety: a Database (and its Statements) is used from one thread at a time.
#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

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
  /// NaN (undefined) is stored as NULL; ±∞ (a convergence time "never") as the IEEE value.
  void bind(int i, double v) {
    if (std::isnan(v))
      sqlite3_bind_null(stmt_, i);
    else
      sqlite3_bind_double(stmt_, i, v);
  }
  void bind_null(int i) { sqlite3_bind_null(stmt_, i); }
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
  /// The storage class of column i of the current row (SQLITE_INTEGER, SQLITE_FLOAT, ...).
  int type(int i) const { return sqlite3_column_type(stmt_, i); }
  int columns() const { return sqlite3_column_count(stmt_); }
  /// Column i's bytes as SQLite holds them (text or blob), for checksums.
  std::string bytes(int i) const {
    const void* data = sqlite3_column_blob(stmt_, i);
    return data ? std::string(static_cast<const char*>(data),
                              static_cast<std::size_t>(sqlite3_column_bytes(stmt_, i)))
                : std::string();
  }
  std::string text(int i) const {
    const unsigned char* t = sqlite3_column_text(stmt_, i);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

/// The SQL that creates the tables of the header comment.
std::string results_schema_sql();
/// The series values (columns after plant … k) the database's series table holds: every one
/// of vocabulary::series_columns(), or a leading part of them in a database written before
/// the estimators at the vocabulary's end existed (which that campaign cannot have run).
std::size_t stored_series_width(Database& db);
/// Creates a new hinfmc database at `path` (which must not exist) with the schema.
std::unique_ptr<Database> create_results_database(const std::string& path);
/// Opens an existing hinfmc database for writing; InputError (and the file untouched) when
/// it is missing, not an SQLite file, foreign, corrupt, or of another schema.
std::unique_ptr<Database> open_results_writable(const std::string& path);
/// Read-only view of a campaign database for export, statistics, reports and merge.
/// InputError (naming the path) for a missing, foreign or corrupt file.
std::unique_ptr<Database> open_results_read_only(const std::string& path);

/// DIR/results.sqlite: the campaign database of an output directory.
std::string results_database_path(const std::string& dir);

/// Current UTC time, ISO 8601.
std::string utc_now();

}  // namespace hinfmc::study
