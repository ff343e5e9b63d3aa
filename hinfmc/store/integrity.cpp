#include "hinfmc/store/integrity.hpp"

#include <algorithm>
#include <boost/crc.hpp>
#include <cstring>
#include <functional>
#include <memory>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/sim/nlpv_model.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"

namespace hinfmc::study {

namespace {

/// CRC-64/XZ.
using Crc64 = boost::crc_optimal<64, 0x42F0E1EBA9EA3693ULL, ~0ULL, ~0ULL, true, true>;

constexpr const char* kEdited = " (a damaged or edited database)";

[[noreturn]] void refuse(const Database& db, const std::string& what) {
  throw InputError(db.path() + ": " + what + kEdited);
}

std::string trial_text(std::int64_t trial) {
  return "trial " + std::to_string(trial);
}

/// Adds the value of column `i` of `s`'s current row: its storage class, then its bytes.
void add_value(Crc64& crc, const Statement& s, int i) {
  const int type = s.type(i);
  const unsigned char tag = static_cast<unsigned char>(type);
  crc.process_byte(tag);
  if (type == SQLITE_INTEGER) {
    const std::int64_t v = s.integer(i);
    crc.process_bytes(&v, sizeof v);
  } else if (type == SQLITE_FLOAT) {
    const double v = s.real(i);
    crc.process_bytes(&v, sizeof v);
  } else if (type == SQLITE_TEXT || type == SQLITE_BLOB) {
    const std::string bytes = s.bytes(i);
    const std::uint64_t size = bytes.size();
    crc.process_bytes(&size, sizeof size);
    crc.process_bytes(bytes.data(), bytes.size());
  }
}

std::int64_t stored(const Crc64& crc) {
  return static_cast<std::int64_t>(crc.checksum());
}

/// A column as the schema declares it: its name and the storage classes it may hold.
struct Column {
  std::string name;
  int type;  ///< SQLITE_INTEGER, SQLITE_FLOAT or SQLITE_TEXT
  bool nullable;
};

std::vector<Column> columns_of(Database& db, const std::string& table) {
  Statement info(db, ("PRAGMA table_info(" + table + ")").c_str());
  std::vector<Column> columns;
  while (info.step()) {
    const std::string declared = info.text(2);
    const int type = declared == "INTEGER" ? SQLITE_INTEGER
                     : declared == "REAL"  ? SQLITE_FLOAT
                                           : SQLITE_TEXT;
    columns.push_back({info.text(1), type, info.integer(3) == 0});
  }
  return columns;
}

const char* class_name(int type) {
  switch (type) {
    case SQLITE_INTEGER:
      return "INTEGER";
    case SQLITE_FLOAT:
      return "REAL";
    case SQLITE_TEXT:
      return "TEXT";
    case SQLITE_BLOB:
      return "BLOB";
    default:
      return "NULL";
  }
}

/// The rows of one result table per trial index, in primary-key order: counted, checksummed,
/// and each value checked against its column and the table's domains.
class TableRows {
 public:
  /// Every row of `table`, or (`one_trial`) those of `trial`. `check`: refuse values
  /// outside their column's type and the domains (a reader's check; the writer checksums
  /// what it has just written).
  TableRows(Database& db, const std::string& table, const std::string& order, bool one_trial,
            std::int64_t trial, bool check)
      : db_(db),
        check_(check),
        table_(table),
        columns_(columns_of(db, table)),
        s_(db,
           ("SELECT * FROM " + table + (one_trial ? " WHERE trial = ?" : "") + " ORDER BY " + order)
               .c_str()) {
    for (std::size_t i = 0; i < columns_.size(); ++i) {
      if (columns_[i].name == "trial") trial_column_ = static_cast<int>(i);
      if (columns_[i].name == "state") state_column_ = static_cast<int>(i);
      if (columns_[i].name == "estimator") estimator_column_ = static_cast<int>(i);
      if (columns_[i].name == "status") status_column_ = static_cast<int>(i);
    }
    if (one_trial) s_.bind(1, trial);
    advance();
  }

  /// The rows of `trial`, after refusing any row of an earlier trial (it has no checksum).
  std::pair<std::int64_t, std::int64_t> take(std::int64_t trial) {
    if (has_row_ && current_trial() < trial)
      refuse(db_, table_ + ": " + trial_text(current_trial()) + " has rows but no checksum");
    Crc64 crc;
    std::int64_t rows = 0;
    while (has_row_ && current_trial() == trial) {
      if (check_) check_row(trial);
      for (int i = 0; i < static_cast<int>(columns_.size()); ++i) add_value(crc, s_, i);
      ++rows;
      advance();
    }
    return {rows, stored(crc)};
  }

  /// Refuses a row left over after the last checksummed trial.
  void expect_no_more() const {
    if (has_row_)
      refuse(db_, table_ + ": " + trial_text(current_trial()) + " has rows but no checksum");
  }

 private:
  void advance() {
    has_row_ = s_.step();
    // The trial is read as an integer to order the rows; a trial of another storage class
    // is refused before (SQLite's conversion would make the type check meaningless).
    if (has_row_ && check_ && s_.type(trial_column_) != SQLITE_INTEGER)
      refuse(db_, table_ + ": a row's trial holds " + class_name(s_.type(trial_column_)) +
                      ", expected INTEGER");
  }
  std::int64_t current_trial() const { return s_.integer(trial_column_); }

  void check_row(std::int64_t trial) const {
    const std::string where = table_ + ": " + trial_text(trial) + ": ";
    for (std::size_t i = 0; i < columns_.size(); ++i) {
      const Column& c = columns_[i];
      const int type = s_.type(static_cast<int>(i));
      if (!(type == c.type || (type == SQLITE_NULL && c.nullable)))
        refuse(db_, where + c.name + " holds " + class_name(type) + ", expected " +
                        class_name(c.type) + (c.nullable ? " or NULL" : ""));
    }
    if (state_column_ >= 0) {
      const std::int64_t state = s_.integer(state_column_);
      if (state < 1 || state > sim::kStates)
        refuse(db_, where + "state = " + std::to_string(state) + ", expected 1.." +
                        std::to_string(sim::kStates));
    }
    if (estimator_column_ >= 0 && !vocabulary::find_estimator(s_.text(estimator_column_)))
      refuse(db_, where + "estimator is not one of " + vocabulary::estimator_names());
    if (status_column_ >= 0 && s_.text(status_column_) != "ok" &&
        s_.text(status_column_) != "failed")
      refuse(db_, where + "status is neither ok nor failed");
  }

  Database& db_;
  bool check_;
  std::string table_;
  std::vector<Column> columns_;
  Statement s_;
  bool has_row_ = false;
  int trial_column_ = 0, state_column_ = -1, estimator_column_ = -1, status_column_ = -1;
};

struct ResultTable {
  const char* name;
  const char* order;  ///< the primary key's order, trial first
};

constexpr ResultTable kResultTables[] = {
    {"trials", "trial, plant, scenario, measurement, sweep_point"},
    {"metrics", "trial, plant, scenario, measurement, sweep_point, estimator, state"},
    {"series", "trial, plant, scenario, measurement, sweep_point, k"},
};

/// The campaign row's checksum: every column but id and checksum, in schema order.
std::int64_t campaign_checksum(Database& db) {
  std::string columns;
  for (const Column& c : columns_of(db, "campaign"))
    if (c.name != "id" && c.name != "checksum") columns += (columns.empty() ? "" : ", ") + c.name;
  Statement s(db, ("SELECT " + columns + " FROM campaign WHERE id = 1").c_str());
  Crc64 crc;
  if (s.step())
    for (int i = 0; i < s.columns(); ++i) add_value(crc, s, i);
  return stored(crc);
}

}  // namespace

void record_trial_checksums(Database& db, const std::vector<std::int64_t>& trials,
                            const std::vector<std::int64_t>& with_series) {
  Statement insert(db, "INSERT INTO trial_checksums VALUES (?, ?, ?, ?, ?, ?, ?)");
  for (std::int64_t trial : trials) {
    insert.bind(1, trial);
    int at = 2;
    for (const ResultTable& table : kResultTables) {
      const bool scan =
          std::string(table.name) != "series" ||
          std::find(with_series.begin(), with_series.end(), trial) != with_series.end();
      std::pair<std::int64_t, std::int64_t> digest{0, stored(Crc64())};
      if (scan) digest = TableRows(db, table.name, table.order, true, trial, false).take(trial);
      insert.bind(at++, digest.first);
      insert.bind(at++, digest.second);
    }
    insert.step();
    insert.reset();
  }
}

void copy_trial_checksums(Database& db, const char* schema) {
  db.exec(std::string("INSERT INTO trial_checksums SELECT * FROM ") + schema + ".trial_checksums");
}

void record_campaign_checksum(Database& db) {
  Statement s(db, "UPDATE campaign SET checksum = ? WHERE id = 1");
  s.bind(1, campaign_checksum(db));
  s.step();
}

void verify_integrity(Database& db) {
  Statement campaign(db,
                     "SELECT checksum, typeof(checksum), first_trial, end_trial, "
                     "finished_at IS NOT NULL, trials FROM campaign WHERE id = 1");
  if (!campaign.step()) refuse(db, "campaign: no campaign row");
  if (campaign.type(0) != SQLITE_INTEGER || campaign.integer(0) != campaign_checksum(db))
    refuse(db, "campaign: the row differs from its checksum");
  const std::int64_t first = campaign.integer(2), end = campaign.integer(3);
  const bool finished = campaign.integer(4) != 0;
  if (!(0 <= first && first <= end && end <= campaign.integer(5)))
    refuse(db, "campaign: trials " + std::to_string(first) + ".." + std::to_string(end) +
                   " are not a range of the campaign's " + std::to_string(campaign.integer(5)));

  std::vector<std::unique_ptr<TableRows>> tables;
  for (const ResultTable& table : kResultTables)
    tables.push_back(std::make_unique<TableRows>(db, table.name, table.order, false, 0, true));
  Statement checksums(db, "SELECT * FROM trial_checksums ORDER BY trial");
  std::int64_t committed = 0;
  while (checksums.step()) {
    for (int i = 0; i < checksums.columns(); ++i)
      if (checksums.type(i) != SQLITE_INTEGER)
        refuse(db, "trial_checksums: a value is not an integer");
    const std::int64_t trial = checksums.integer(0);
    if (trial < first || trial >= end)
      refuse(db, "trial_checksums: " + trial_text(trial) + " lies outside the campaign's trials " +
                     std::to_string(first) + ".." + std::to_string(end - 1));
    if (checksums.integer(1) < 1)
      refuse(db, "trial_checksums: " + trial_text(trial) + " claims no trials rows");
    for (std::size_t t = 0; t < tables.size(); ++t) {
      const auto [rows, checksum] = tables[t]->take(trial);
      const std::int64_t expected_rows = checksums.integer(static_cast<int>(1 + 2 * t));
      const std::string where = std::string(kResultTables[t].name) + ": " + trial_text(trial);
      if (rows != expected_rows)
        refuse(db, where + " has " + std::to_string(rows) + " rows, its checksum covers " +
                       std::to_string(expected_rows));
      if (checksum != checksums.integer(static_cast<int>(2 + 2 * t)))
        refuse(db, where + ": the rows differ from their checksum");
    }
    ++committed;
  }
  for (const auto& table : tables) table->expect_no_more();
  if (finished && committed != end - first)
    refuse(db, "the campaign is finished, but trial_checksums holds " + std::to_string(committed) +
                   " of its " + std::to_string(end - first) + " trials");
}

}  // namespace hinfmc::study
