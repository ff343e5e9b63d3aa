#pragma once
// Opening a campaign's store for a run: checking the output directory, creating
// DIR/results.sqlite for a new campaign, or reopening it to resume one (only when it holds
// this very campaign and shard). InputError, with nothing written, otherwise.
#include <cstdint>
#include <memory>
#include <string>

#include "hinfmc/engine/block_plan.hpp"
#include "hinfmc/store/result_store.hpp"

namespace hinfmc::study {

/// One writer per campaign directory: an advisory lock (flock) on DIR/.hinfmc.lock, held
/// for the object's lifetime and released by the kernel however the process ends. Within
/// one process it is re-entrant (a count per directory), so a command can hold it across the
/// run, the summary and the report that each take it too.
class CampaignLock {
 public:
  /// Takes the lock of the existing directory `dir`; InputError naming `option`, `dir` and
  /// the holder's process id when another process holds it.
  CampaignLock(const std::string& dir, const std::string& option);
  ~CampaignLock();
  CampaignLock(const CampaignLock&) = delete;
  CampaignLock& operator=(const CampaignLock&) = delete;

 private:
  std::string key_;  ///< the lock file's canonical path
};

/// For a new campaign: creates `out_dir` if needed and checks it is writable and holds no
/// database yet. Writes nothing else.
void prepare_output_directory(const std::string& out_dir);

/// Creates the database of a new campaign in a prepared directory.
std::unique_ptr<ResultStore> create_campaign_store(const std::string& out_dir,
                                                   const CampaignRecord& record);

struct ResumedStore {
  std::unique_ptr<ResultStore> store;
  TrialRanges done;       ///< trial indices already stored
  bool finished = false;  ///< the campaign was marked finished
};
/// Reopens DIR/results.sqlite to continue `record`'s campaign: refuses a database of
/// another configuration or shard.
ResumedStore resume_campaign_store(const std::string& out_dir, const CampaignRecord& record);

}  // namespace hinfmc::study
