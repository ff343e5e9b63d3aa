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
