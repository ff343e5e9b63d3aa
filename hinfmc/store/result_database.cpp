#include "hinfmc/store/result_database.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <vector>

#include "hinfmc/vocabulary/metric_table.hpp"
#include "hinfmc/vocabulary/series.hpp"

namespace hinfmc::study {

namespace {

constexpr int kApplicationId = 0x48494e46;  // "HINF"
constexpr int kSchemaVersion = 4;           // 3: sweep_point; 4: checksums

/// The result columns this build's vocabulary gives the metrics and series tables.
std::vector<std::string> expected_columns(const std::string& table) {
  if (table == "metrics") {
    std::vector<std::string> columns{"trial",       "plant",     "scenario", "measurement",
                                     "sweep_point", "estimator", "state"};
    for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) columns.push_back(m.name);
    columns.push_back(vocabulary::kDivergedColumn);
    columns.push_back(vocabulary::kDivergedAtColumn);
    return columns;
  }
  std::vector<std::string> columns{"plant", "scenario", "measurement", "sweep_point", "trial", "k"};
  for (const std::string& c : vocabulary::series_columns()) columns.push_back(c);
  return columns;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

std::int64_t pragma_integer(Database& db, const char* pragma) {
  Statement s(db, pragma);
  return s.step() ? s.integer(0) : -1;
}

/// A read-only connection met the journal of a transaction that was interrupted (a killed
/// run, or a commit that failed on a full disk or a locked directory): only a writable
/// connection can roll it back.
struct HotJournal : InputError {
  explicit HotJournal(const std::string& path)
      : InputError(path + ": holds an interrupted transaction's journal (" + path +
                   "-journal) that only a writable connection can roll back; make the file and "
                   "its directory writable, then run the command again") {}
};

/// Refuses (InputError, nothing written) anything that is not an intact hinfmc database.
void validate_database(Database& db) {
  const std::string& path = db.path();
  std::int64_t id;
  try {
    id = pragma_integer(db, "PRAGMA application_id");
  } catch (const std::exception&) {
    const int code = sqlite3_extended_errcode(db.handle());
    if (code == SQLITE_READONLY_ROLLBACK) throw HotJournal(path);
    if (code == SQLITE_NOTADB)
      throw InputError(path + ": not an SQLite database (" + sqlite3_errmsg(db.handle()) + ")");
    throw InputError(path + ": cannot read the database (" + sqlite3_errmsg(db.handle()) + ")");
  }
  if (id != kApplicationId)
    throw InputError(path + ": not an hinfmc results database (foreign SQLite file)");
  if (pragma_integer(db, "PRAGMA user_version") != kSchemaVersion)
    throw InputError(path + ": hinfmc results schema version " +
                     std::to_string(pragma_integer(db, "PRAGMA user_version")) + ", expected " +
                     std::to_string(kSchemaVersion));
  std::string check;
  try {
    Statement s(db, "PRAGMA quick_check");
    check = s.step() ? s.text(0) : "no answer";
  } catch (const std::exception& e) {
    check = e.what();
  }
  if (check != "ok") throw InputError(path + ": corrupt database (" + check + ")");
  // The result columns follow the vocabulary: a database written by a build with other
  // metrics or estimators is refused here, before any read or write relies on them. New
  // estimators join the vocabulary at its end, so an earlier build's series table is a
  // leading part of today's (with at least the time and the true state), and is read so.
  for (const char* table : {"metrics", "series"}) {
    Statement info(db, (std::string("PRAGMA table_info(") + table + ")").c_str());
    std::vector<std::string> stored;
    while (info.step()) stored.push_back(info.text(1));
    std::vector<std::string> expected = expected_columns(table);
    constexpr auto kSeriesKeyAndTruth = static_cast<std::size_t>(6 + 1 + vocabulary::kSeriesStates);
    if (std::string(table) == "series" && stored.size() >= kSeriesKeyAndTruth &&
        stored.size() < expected.size() &&
        (stored.size() - kSeriesKeyAndTruth) % vocabulary::kSeriesStates == 0 &&
        std::equal(stored.begin(), stored.end(), expected.begin()))
      expected.resize(stored.size());
    if (stored != expected)
      throw InputError(path + ": its " + table + " table has the columns (" + joined(stored) +
                       "), this build of hinfmc expects (" + joined(expected) +
                       "); it was written with another results vocabulary");
  }
  Statement count(db, "SELECT COUNT(*) FROM campaign");
  if (!count.step() || count.integer(0) != 1)
    throw InputError(path + ": corrupt database (expected one campaign row)");
}

}  // namespace

Database::Database(const std::string& path, int flags) : path_(path) {
  // One thread at a time per connection (the class's contract): no per-call mutex, which
  // otherwise costs a lock and an unlock for every column read.
  if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": cannot open the database (" + message + ")");
  }
  // A writer waits for readers: a reader holds the database's shared lock for one statement
  // at a time, the longest being the integrity check's scan (seconds for millions of rows),
  // and a campaign's commit must outwait it rather than fail.
  sqlite3_busy_timeout(db_, (flags & SQLITE_OPEN_READWRITE) ? 600000 : 5000);
}

Database::~Database() {
  sqlite3_close(db_);
}

void Database::exec(const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : "unknown error";
    sqlite3_free(error);
    throw std::runtime_error(path_ + ": " + message);
  }
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

std::string results_schema_sql() {
  std::string metrics;
  for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
    metrics += std::string(m.name) + " REAL, ";
  std::string series;
  for (const std::string& column : vocabulary::series_columns()) series += ", " + column + " REAL";
  return "CREATE TABLE campaign (\n"
         "  id INTEGER PRIMARY KEY CHECK (id = 1),\n"
         "  name TEXT NOT NULL, seed INTEGER NOT NULL, trials INTEGER NOT NULL,\n"
         "  shard_index INTEGER NOT NULL, shard_count INTEGER NOT NULL,\n"
         "  first_trial INTEGER NOT NULL, end_trial INTEGER NOT NULL,\n"
         "  config_json TEXT NOT NULL, config_source TEXT NOT NULL, config_text TEXT NOT NULL,\n"
         "  version TEXT NOT NULL, started_at TEXT NOT NULL, finished_at TEXT, design_json TEXT,\n"
         "  checksum INTEGER);\n"
         "CREATE TABLE trials (\n"
         "  trial INTEGER NOT NULL, plant TEXT NOT NULL, scenario TEXT NOT NULL,\n"
         "  measurement TEXT NOT NULL, sweep_point INTEGER NOT NULL,\n"
         "  payload REAL, delta_a_norm REAL, uncertainty_norm REAL,\n"
         "  covered INTEGER, status TEXT NOT NULL, reason TEXT NOT NULL,\n"
         "  wall_seconds REAL NOT NULL, l2_gain REAL,\n"
         "  PRIMARY KEY (trial, plant, scenario, measurement, sweep_point)) WITHOUT ROWID;\n"
         "CREATE TABLE metrics (\n"
         "  trial INTEGER NOT NULL, plant TEXT NOT NULL, scenario TEXT NOT NULL,\n"
         "  measurement TEXT NOT NULL, sweep_point INTEGER NOT NULL, estimator TEXT NOT NULL,\n"
         "  state INTEGER NOT NULL,\n  " +
         metrics + vocabulary::kDivergedColumn + " INTEGER NOT NULL, " +
         vocabulary::kDivergedAtColumn +
         " REAL,\n"
         "  PRIMARY KEY (trial, plant, scenario, measurement, sweep_point, estimator, state))\n"
         "  WITHOUT ROWID;\n"
         "CREATE TABLE series (\n"
         "  plant TEXT NOT NULL, scenario TEXT NOT NULL, measurement TEXT NOT NULL,\n"
         "  sweep_point INTEGER NOT NULL, trial INTEGER NOT NULL, k INTEGER NOT NULL" +
         series +
         ",\n"
         "  PRIMARY KEY (plant, scenario, measurement, sweep_point, k)) WITHOUT ROWID;\n"
         "CREATE TABLE trial_checksums (\n"
         "  trial INTEGER PRIMARY KEY, trials_rows INTEGER NOT NULL,\n"
         "  trials_checksum INTEGER NOT NULL, metrics_rows INTEGER NOT NULL,\n"
         "  metrics_checksum INTEGER NOT NULL, series_rows INTEGER NOT NULL,\n"
         "  series_checksum INTEGER NOT NULL) WITHOUT ROWID;\n";
}

std::size_t stored_series_width(Database& db) {
  Statement info(db, "PRAGMA table_info(series)");
  std::size_t columns = 0;
  while (info.step()) ++columns;
  return columns > 6 ? std::min(columns - 6, vocabulary::kSeriesWidth) : 0;
}

std::unique_ptr<Database> create_results_database(const std::string& path) {
  if (std::filesystem::exists(path))
    throw InputError(path + ": already exists; a new campaign needs a directory without one");
  auto db = std::make_unique<Database>(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db->exec("PRAGMA synchronous = NORMAL;");
  db->exec("BEGIN");
  db->exec(results_schema_sql());
  db->exec("PRAGMA application_id = " + std::to_string(kApplicationId));
  db->exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  db->exec("COMMIT");
  return db;
}

std::unique_ptr<Database> open_results_writable(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no campaign database to resume");
  // Opening and validating only read (SQLite may roll back the journal of a killed
  // transaction, which restores the last committed state); nothing is written before the
  // file has proven to be an intact hinfmc database.
  auto db = std::make_unique<Database>(path, SQLITE_OPEN_READWRITE);
  validate_database(*db);
  return db;
}

std::unique_ptr<Database> open_results_read_only(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such results database");
  auto db = std::make_unique<Database>(path, SQLITE_OPEN_READONLY);
  try {
    validate_database(*db);
  } catch (const HotJournal& hot) {
    // Rolling the journal back restores the last committed state (SQLite's own recovery,
    // what any writer would do first); a reader has to permit it to see the rows at all. It
    // rewrites the database file and deletes the journal, so both the file and its directory
    // must be writable (as root, only chattr +i or a read-only mount says no).
    const std::string directory = std::filesystem::path(path).parent_path().string();
    if (::access(path.c_str(), W_OK) != 0 ||
        ::access(directory.empty() ? "." : directory.c_str(), W_OK | X_OK) != 0)
      throw;
    db.reset();
    try {
      Database recovery(path, SQLITE_OPEN_READWRITE);
      validate_database(recovery);
    } catch (const std::exception&) {
      // The rollback itself failed when the journal is still there: the same advice holds.
      // Otherwise the recovered file failed validation and says why.
      if (std::filesystem::exists(path + "-journal")) throw hot;
      throw;
    }
    // Readers never write: read on a read-only connection again, now past the journal.
    db = std::make_unique<Database>(path, SQLITE_OPEN_READONLY);
    validate_database(*db);
  }
  return db;
}

std::string results_database_path(const std::string& dir) {
  return (std::filesystem::path(dir) / "results.sqlite").string();
}

}  // namespace hinfmc::study
