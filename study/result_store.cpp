#include "study/result_store.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>

#include "study/errors.hpp"

namespace hinfmc::study {

namespace {

constexpr int kApplicationId = 0x48494e46;  // "HINF"
constexpr int kSchemaVersion = 1;

const char* const kSchema = R"sql(
CREATE TABLE campaign (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL, seed INTEGER NOT NULL, trials INTEGER NOT NULL,
  shard_index INTEGER NOT NULL, shard_count INTEGER NOT NULL,
  first_trial INTEGER NOT NULL, end_trial INTEGER NOT NULL,
  config_json TEXT NOT NULL, config_source TEXT NOT NULL, config_text TEXT NOT NULL,
  version TEXT NOT NULL, started_at TEXT NOT NULL, finished_at TEXT, design_json TEXT);
CREATE TABLE trials (
  trial INTEGER NOT NULL, plant TEXT NOT NULL, scenario TEXT NOT NULL,
  payload REAL, delta_a_norm REAL, status TEXT NOT NULL, reason TEXT NOT NULL,
  wall_seconds REAL NOT NULL, l2_gain REAL,
  PRIMARY KEY (trial, plant, scenario)) WITHOUT ROWID;
CREATE TABLE metrics (
  trial INTEGER NOT NULL, plant TEXT NOT NULL, scenario TEXT NOT NULL,
  estimator TEXT NOT NULL, state INTEGER NOT NULL,
  rmse REAL, nrmse REAL, r2 REAL, diverged INTEGER NOT NULL, diverged_at REAL,
  PRIMARY KEY (trial, plant, scenario, estimator, state)) WITHOUT ROWID;
CREATE TABLE series (
  plant TEXT NOT NULL, scenario TEXT NOT NULL, trial INTEGER NOT NULL, k INTEGER NOT NULL,
  t REAL, x1 REAL, x2 REAL, x3 REAL, x4 REAL, hinf_x1 REAL, hinf_x2 REAL, hinf_x3 REAL,
  hinf_x4 REAL, ekf_x1 REAL, ekf_x2 REAL, ekf_x3 REAL, ekf_x4 REAL,
  PRIMARY KEY (plant, scenario, k)) WITHOUT ROWID;
)sql";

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
  Statement count(db, "SELECT COUNT(*) FROM campaign");
  if (!count.step() || count.integer(0) != 1)
    throw InputError(path + ": corrupt database (expected one campaign row)");
}

}  // namespace

Database::Database(const std::string& path, int flags) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": cannot open the database (" + message + ")");
  }
  sqlite3_busy_timeout(db_, 5000);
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

ResultStore::ResultStore(std::unique_ptr<Database> db) : db_(std::move(db)) {}

ResultStore ResultStore::create(const std::string& path, const CampaignRecord& c) {
  if (std::filesystem::exists(path))
    throw InputError(path + ": already exists; use --resume to continue it or another --out");
  auto db = std::make_unique<Database>(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db->exec("PRAGMA synchronous = NORMAL;");
  db->exec("BEGIN");
  db->exec(kSchema);
  db->exec("PRAGMA application_id = " + std::to_string(kApplicationId));
  db->exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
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
  db->exec("COMMIT");
  return ResultStore(std::move(db));
}

ResultStore ResultStore::open_existing(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no campaign database to resume");
  // Opening and validating only read (SQLite may roll back the journal of a killed
  // transaction, which restores the last committed state); nothing is written before the
  // file has proven to be an intact hinfmc database.
  auto db = std::make_unique<Database>(path, SQLITE_OPEN_READWRITE);
  validate_database(*db);
  return ResultStore(std::move(db));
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

CampaignRecord read_campaign(Database& db) {
  Statement s(db,
              "SELECT name, seed, trials, shard_index, shard_count, first_trial, end_trial, "
              "config_json, config_source, config_text, version, started_at, "
              "COALESCE(finished_at, ''), COALESCE(design_json, '') FROM campaign WHERE id = 1");
  if (!s.step()) throw InputError(db.path() + ": corrupt database (no campaign row)");
  CampaignRecord c;
  c.name = s.text(0);
  c.seed = static_cast<std::uint64_t>(s.integer(1));
  c.trials = s.integer(2);
  c.shard_index = s.integer(3);
  c.shard_count = s.integer(4);
  c.first_trial = s.integer(5);
  c.end_trial = s.integer(6);
  c.config_json = s.text(7);
  c.config_source = s.text(8);
  c.config_text = s.text(9);
  c.version = s.text(10);
  c.started_at = s.text(11);
  c.finished_at = s.text(12);
  c.design_json = s.text(13);
  return c;
}

CampaignRecord ResultStore::campaign() const {
  return read_campaign(*db_);
}

std::set<std::int64_t> ResultStore::completed_trials() const {
  Statement s(*db_, "SELECT DISTINCT trial FROM trials");
  std::set<std::int64_t> done;
  while (s.step()) done.insert(s.integer(0));
  return done;
}

void ResultStore::write_block(const std::vector<TrialRecord>& records) {
  db_->exec("BEGIN IMMEDIATE");
  try {
    Statement trial(*db_,
                    "INSERT INTO trials (trial, plant, scenario, payload, delta_a_norm, status, "
                    "reason, wall_seconds, l2_gain) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    Statement metric(*db_,
                     "INSERT INTO metrics (trial, plant, scenario, estimator, state, rmse, nrmse, "
                     "r2, diverged, diverged_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    Statement series(
        *db_, "INSERT INTO series VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const TrialRecord& r : records) {
      for (std::size_t k = 0; k < r.series.size(); ++k) {
        series.bind(1, r.plant);
        series.bind(2, r.scenario);
        series.bind(3, r.trial);
        series.bind(4, static_cast<std::int64_t>(k));
        for (int c = 0; c < 13; ++c) series.bind(5 + c, r.series[k][static_cast<std::size_t>(c)]);
        series.step();
        series.reset();
      }
      trial.bind(1, r.trial);
      trial.bind(2, r.plant);
      trial.bind(3, r.scenario);
      trial.bind(4, r.failed ? std::numeric_limits<double>::quiet_NaN() : r.result.payload);
      trial.bind(5, r.failed ? std::numeric_limits<double>::quiet_NaN() : r.result.delta_a_norm);
      trial.bind(6, std::string(r.failed ? "failed" : "ok"));
      trial.bind(7, r.reason);
      trial.bind(8, r.wall_seconds);
      trial.bind(9, r.failed ? std::numeric_limits<double>::quiet_NaN() : r.result.l2_gain);
      trial.step();
      trial.reset();
      if (r.failed) continue;
      for (const auto& [name, outcome] :
           {std::pair{"hinf", &r.result.hinf}, std::pair{"ekf", &r.result.ekf}}) {
        for (int state = 0; state < 4; ++state) {
          metric.bind(1, r.trial);
          metric.bind(2, r.plant);
          metric.bind(3, r.scenario);
          metric.bind(4, std::string(name));
          metric.bind(5, static_cast<std::int64_t>(state + 1));
          metric.bind(6, outcome->metrics.rmse[state]);
          metric.bind(7, outcome->metrics.nrmse[state]);
          metric.bind(8, outcome->metrics.r2[state]);
          metric.bind(9, static_cast<std::int64_t>(outcome->diverged));
          metric.bind(10, outcome->diverged ? outcome->diverged_at
                                            : std::numeric_limits<double>::quiet_NaN());
          metric.step();
          metric.reset();
        }
      }
    }
    db_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_->handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void ResultStore::set_finished(const std::string& finished_at) {
  Statement s(*db_, "UPDATE campaign SET finished_at = ? WHERE id = 1");
  s.bind(1, finished_at);
  s.step();
}

void ResultStore::set_design(const std::string& design_json) {
  Statement s(*db_, "UPDATE campaign SET design_json = ? WHERE id = 1");
  s.bind(1, design_json);
  s.step();
}

}  // namespace hinfmc::study
