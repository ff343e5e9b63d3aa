#pragma once
// Opening a campaign's store for a run: checking the output directory, creating
// DIR/results.sqlite for a new campaign, or reopening it to resume one (only when it holds
// this very campaign and shard). InputError, with nothing written, otherwise.
#include <cstdint>
#include <memory>
#include <set>
#include <string>

#include "study/result_store.hpp"

namespace hinfmc::study {

/// For a new campaign: creates `out_dir` if needed and checks it is writable and holds no
/// database yet. Writes nothing else.
void prepare_output_directory(const std::string& out_dir);

/// Creates the database of a new campaign in a prepared directory.
std::unique_ptr<ResultStore> create_campaign_store(const std::string& out_dir,
                                                   const CampaignRecord& record);

struct ResumedStore {
  std::unique_ptr<ResultStore> store;
  std::set<std::int64_t> done;  ///< trial indices already stored
};
/// Reopens DIR/results.sqlite to continue `record`'s campaign: refuses a database of
/// another configuration or shard.
ResumedStore resume_campaign_store(const std::string& out_dir, const CampaignRecord& record);

}  // namespace hinfmc::study
