// A campaign database proves its integrity (store/integrity.hpp): 50 random single-row
// edits made with SQLite (an UPDATE of any column, a DELETE or an INSERT, in any table) are
// each refused with exit 2, one line naming the database, by every reader — export, report,
// run --resume, merge, regress and worst-case --campaign — while the pristine copy passes
// all six. A forger who recomputes the checksums still meets the domain checks.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "hinfmc/store/integrity.hpp"
#include "tests/support/cli_runner.hpp"

namespace hinfmc::testing {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTables[] = {"campaign", "trials", "metrics", "series", "trial_checksums"};

class DatabaseIntegrity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(scratch_directory("integrity_suite"));
    std::ofstream(*dir_ / "c.toml") << "[campaign]\nseed = 3\ntrials = 3\nblock_size = 2\n"
                                       "plants = [\"nlpv\"]\nscenarios = [\"paper-1\"]\n";
    const CliRun run = run_hinfmc("run " + config() + " --out " + pristine() + " --quiet");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const CliRun baseline =
        run_hinfmc("regress " + pristine() + " --write-baseline " + baseline_path());
    ASSERT_EQ(baseline.exit_code, 0) << baseline.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string config() { return (*dir_ / "c.toml").string(); }
  static std::string pristine() { return (*dir_ / "pristine").string(); }
  static std::string baseline_path() { return (*dir_ / "baseline.json").string(); }

  /// A copy of the pristine campaign directory (its database alone) at `name`.
  static std::string copy_of_pristine(const std::string& name) {
    const fs::path copy = *dir_ / name;
    fs::remove_all(copy);
    fs::create_directories(copy);
    fs::copy_file(fs::path(pristine()) / "results.sqlite", copy / "results.sqlite");
    return copy.string();
  }

  /// Every reader's command line for the campaign directory `d`.
  static std::vector<std::pair<std::string, std::string>> readers(const std::string& d) {
    return {{"export", "export " + d + " --csv " + d + "/rows.csv"},
            {"report", "report " + d},
            {"resume", "run " + config() + " --out " + d + " --resume --quiet"},
            {"merge", "merge --out " + d + "-merged " + d},
            {"regress", "regress " + d + " --baseline " + baseline_path()},
            {"worst-case", "worst-case " + config() +
                               " --estimator hinf --plant nlpv --scenario paper-1 --campaign " + d +
                               " --evaluations 20 --out " + d + "-worst"}};
  }

  static fs::path* dir_;
};

fs::path* DatabaseIntegrity::dir_ = nullptr;

std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

class EditDatabase {
 public:
  explicit EditDatabase(const std::string& path) {
    if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) ADD_FAILURE() << path;
  }
  ~EditDatabase() { sqlite3_close(db_); }

  /// Applies one random single-row edit; its SQL in words, or "" when SQLite refused it (a
  /// constraint) and another must be drawn.
  std::string random_edit(std::mt19937_64& random) {
    const std::string table = kTables[random() % std::size(kTables)];
    std::int64_t rows = 0;
    query("SELECT COUNT(*) FROM " + table,
          [&](sqlite3_stmt* s) { rows = sqlite3_column_int64(s, 0); });
    if (rows == 0) return "";
    const std::int64_t offset =
        static_cast<std::int64_t>(random() % static_cast<std::uint64_t>(rows));
    std::vector<std::string> columns;
    std::vector<bool> key;
    query("PRAGMA table_info(" + table + ")", [&](sqlite3_stmt* s) {
      columns.push_back(reinterpret_cast<const char*>(sqlite3_column_text(s, 1)));
      key.push_back(sqlite3_column_int(s, 5) > 0);
    });
    std::vector<std::string> literals;  // the row's values as SQL literals (quote())
    std::string select = "SELECT ";
    for (std::size_t i = 0; i < columns.size(); ++i)
      select += (i ? ", quote(" : "quote(") + columns[i] + ")";
    query(select + " FROM " + table + " LIMIT 1 OFFSET " + std::to_string(offset),
          [&](sqlite3_stmt* s) {
            for (std::size_t i = 0; i < columns.size(); ++i)
              literals.push_back(reinterpret_cast<const char*>(sqlite3_column_text(s, int(i))));
          });
    std::string where;
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (key[i] || table == "campaign")
        where +=
            std::string(where.empty() ? " WHERE " : " AND ") + columns[i] + " IS " + literals[i];
    std::string sql;
    const int op = static_cast<int>(random() % 3);
    const std::size_t c = random() % columns.size();
    if (op == 0) {
      // A value the column does not hold (numerically: SQLite stores 9 in a REAL as 9.0).
      const std::string values[] = {"NULL",        "-5",  "1e12",     "9",
                                    "0.123456789", "'x'", "'failed'", "'ekf'"};
      const auto same = [&](const std::string& value) {
        if (value == literals[c]) return true;
        char* end_a = nullptr;
        char* end_b = nullptr;
        const double a = std::strtod(value.c_str(), &end_a);
        const double b = std::strtod(literals[c].c_str(), &end_b);
        return *end_a == '\0' && *end_b == '\0' && a == b;
      };
      std::string value;
      do value = values[random() % std::size(values)];
      while (same(value));
      sql = "UPDATE " + table + " SET " + columns[c] + " = " + value + where;
    } else if (op == 1) {
      sql = "DELETE FROM " + table + where;
    } else {
      // The row again under another key: one key column moved (an integer by 1000, a name
      // by a suffix), or, for the single campaign row, as it is.
      std::vector<std::string> inserted = literals;
      std::size_t k = c;
      while (!key[k] && table != "campaign") k = (k + 1) % columns.size();
      inserted[k] = literals[k].front() == '\'' ? literals[k] + " || 'x'" : literals[k] + " + 1000";
      std::string list;
      for (const std::string& v : inserted) list += (list.empty() ? "" : ", ") + v;
      sql = "INSERT INTO " + table + " VALUES (" + list + ")";
    }
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) return "";
    if (sqlite3_changes(db_) != 1) return "";
    return sql;
  }

  void exec(const std::string& sql) {
    ASSERT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  }

 private:
  template <typename OnRow>
  void query(const std::string& sql, OnRow&& row) {
    sqlite3_stmt* s = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sql;
    while (sqlite3_step(s) == SQLITE_ROW) row(s);
    sqlite3_finalize(s);
  }
  sqlite3* db_ = nullptr;
};

TEST_F(DatabaseIntegrity, EveryReaderAcceptsThePristineCampaign) {
  const std::string d = copy_of_pristine("intact");
  for (const auto& [name, command] : readers(d)) {
    const CliRun run = run_hinfmc(command);
    EXPECT_EQ(run.exit_code, 0) << name << ": " << run.err;
  }
}

TEST_F(DatabaseIntegrity, FiftyRandomSingleRowEditsAreEachRefusedByEveryReader) {
  std::mt19937_64 random(20261220);
  int edits = 0;
  for (int attempt = 0; edits < 50 && attempt < 1000; ++attempt) {
    const std::string d = copy_of_pristine("edit");
    std::string sql;
    {
      EditDatabase db(d + "/results.sqlite");
      sql = db.random_edit(random);
    }
    if (sql.empty()) continue;  // SQLite refused it: not an edit a database can hold
    ++edits;
    for (const auto& [name, command] : readers(d)) {
      const CliRun run = run_hinfmc(command);
      if (name == "export")  // the edit and what the readers say of it, for the log
        std::printf("edit %2d: %s\n  %s", edits, sql.c_str(), run.err.c_str());
      EXPECT_EQ(run.exit_code, 2) << name << " after " << sql << "\n" << run.err;
      EXPECT_EQ(count_lines(run.err), 1) << name << " after " << sql << "\n" << run.err;
      EXPECT_NE(run.err.find("results.sqlite"), std::string::npos)
          << name << " after " << sql << "\n"
          << run.err;
      // Refused before anything is written: no output, no lock, no directory.
      EXPECT_EQ(entries(d), std::vector<std::string>{"results.sqlite"}) << name << " after " << sql;
      EXPECT_FALSE(fs::exists(d + "-merged")) << sql;
      EXPECT_FALSE(fs::exists(d + "-worst")) << sql;
      fs::remove_all(d + "-merged");
      fs::remove_all(d + "-worst");
    }
  }
  EXPECT_EQ(edits, 50);
}

// Someone who edits a row and recomputes its checksum forges the proof, not the domains:
// a state out of range (which once made worst-case write beyond its table), a text metric
// and an unknown estimator are refused by name.
TEST_F(DatabaseIntegrity, AForgedChecksumStillMeetsTheDomainChecks) {
  const std::vector<std::pair<std::string, std::string>> forgeries = {
      {"UPDATE metrics SET state = 9 WHERE trial = 1 AND estimator = 'ekf' AND state = 4",
       "state = 9, expected 1..4"},
      {"UPDATE metrics SET rmse = 'fast' WHERE trial = 2 AND estimator = 'hinf' AND state = 1",
       "rmse holds TEXT, expected REAL or NULL"},
      {"UPDATE metrics SET estimator = 'kalman' WHERE trial = 0 AND estimator = 'ukf' AND "
       "state = 2",
       "estimator is not one of"},
      {"UPDATE trials SET status = 'maybe' WHERE trial = 1", "status is neither ok nor failed"}};
  for (const auto& [sql, message] : forgeries) {
    const std::string d = copy_of_pristine("forged");
    {
      EditDatabase db(d + "/results.sqlite");
      db.exec(sql);
      const std::string trial = sql.substr(sql.find("trial = ") + 8, 1);
      db.exec("DELETE FROM trial_checksums WHERE trial = " + trial);
    }
    {
      study::Database db(d + "/results.sqlite", SQLITE_OPEN_READWRITE);
      const std::int64_t trial = std::stoll(sql.substr(sql.find("trial = ") + 8, 1));
      study::record_trial_checksums(
          db, {trial}, trial == 0 ? std::vector<std::int64_t>{0} : std::vector<std::int64_t>{});
    }
    for (const auto& [name, command] : readers(d)) {
      const CliRun run = run_hinfmc(command);
      EXPECT_EQ(run.exit_code, 2) << name << " after " << sql << "\n" << run.err;
      EXPECT_NE(run.err.find(message), std::string::npos) << name << ": " << run.err;
      fs::remove_all(d + "-merged");
      fs::remove_all(d + "-worst");
    }
  }
}

}  // namespace
}  // namespace hinfmc::testing
