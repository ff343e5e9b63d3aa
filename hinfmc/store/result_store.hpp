#pragma once
// Writing a campaign into its database (store/result_database.hpp has the schema): the
// campaign row, then trials a block per transaction — a killed run loses at most the block
// in flight, and a block is either wholly present or absent.
//
// Thread safety: a ResultStore is used from one thread (the engine's committing thread).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hinfmc/model/trial_record.hpp"
#include "hinfmc/store/result_database.hpp"

namespace hinfmc::study {

class ResultStore {
 public:
  /// Creates a new database (the file must not exist). InputError when it cannot.
  static ResultStore create(const std::string& path, const CampaignRecord& campaign);
  /// Opens an existing hinfmc database for writing more trials. InputError (and the file
  /// untouched) when it is missing, not an SQLite file, foreign, corrupt, of another schema,
  /// or fails its integrity check (store/integrity.hpp).
  static ResultStore open_existing(const std::string& path);

  /// The block's rows and each of its trial indices' checksums, in one transaction.
  void write_block(const std::vector<TrialRecord>& records);
  /// Copies every trial, metric, series and checksum row of the hinfmc database at `path` (a shard
  /// of the same campaign) into this one, in one transaction.
  void append_from(const std::string& path);
  /// The per-cell indexes the summary and the report query by (built by set_finished()).
  void build_indexes();
  void set_finished(const std::string& finished_at);
  void set_design(const std::string& design_json);
  Database& database() { return *db_; }

 private:
  explicit ResultStore(std::unique_ptr<Database> db);
  /// Sets one column of the campaign row and its checksum, in one transaction.
  void update_campaign(const char* column, const std::string& value);
  std::unique_ptr<Database> db_;
};

}  // namespace hinfmc::study
