#pragma once
// Writing a campaign into its database (study/result_database.hpp has the schema): the
// campaign row, then trials a block per transaction — a killed run loses at most the block
// in flight, and a block is either wholly present or absent.
//
// Thread safety: a ResultStore is used from one thread (the engine's committing thread).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "study/result_database.hpp"
#include "study/trial.hpp"
#include "vocabulary/series.hpp"

namespace hinfmc::study {

/// One row of `trials` with its metrics: a trial index on one plant and scenario.
struct TrialRecord {
  std::int64_t trial = 0;
  std::string plant, scenario;
  bool failed = false;
  std::string reason;  ///< why it failed (empty when it did not)
  double wall_seconds = 0;
  TrialResult result;  ///< meaningful unless failed
  /// The series rows (vocabulary/series.hpp) when this is the representative trial.
  std::vector<vocabulary::SeriesRow> series;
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

class ResultStore {
 public:
  /// Creates a new database (the file must not exist). InputError when it cannot.
  static ResultStore create(const std::string& path, const CampaignRecord& campaign);
  /// Opens an existing hinfmc database for writing more trials. InputError (and the file
  /// untouched) when it is missing, not an SQLite file, foreign, corrupt, or of another schema.
  static ResultStore open_existing(const std::string& path);

  void write_block(const std::vector<TrialRecord>& records);
  /// Copies every trial, metric and series row of the hinfmc database at `path` (a shard of
  /// the same campaign) into this one, in one transaction.
  void append_from(const std::string& path);
  void set_finished(const std::string& finished_at);
  void set_design(const std::string& design_json);
  Database& database() { return *db_; }

 private:
  explicit ResultStore(std::unique_ptr<Database> db);
  std::unique_ptr<Database> db_;
};

}  // namespace hinfmc::study
