#include "hinfmc/store/shard_merge.hpp"

#include <algorithm>
#include <filesystem>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/store/campaign_store.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/store/result_store.hpp"

namespace hinfmc::study {

MergeSummary merge_shards(const std::vector<std::string>& inputs, const std::string& out_dir) {
  namespace fs = std::filesystem;
  if (inputs.empty()) throw InputError("merge: expected at least one shard directory");
  std::vector<CampaignRecord> shards;
  for (const std::string& dir : inputs)
    shards.push_back(ResultReader::open_directory(dir).campaign());
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    if (shards[i].config_json != shards[0].config_json)
      throw InputError(inputs[i] + ": its campaign configuration differs from " + inputs[0] +
                       "'s; only shards of one campaign can be merged");
    if (shards[i].finished_at.empty())
      throw InputError(inputs[i] +
                       ": the shard is unfinished; resume its run to complete it first");
    for (const auto& [first, end] : ranges)
      if (shards[i].first_trial < end && first < shards[i].end_trial)
        throw InputError(inputs[i] + ": its trials overlap another shard's");
    ranges.emplace_back(shards[i].first_trial, shards[i].end_trial);
  }
  // The merged database claims the whole campaign, so the shards must cover it: a gap or a
  // missing shard is named, not hidden behind a range the database does not hold.
  std::sort(ranges.begin(), ranges.end());
  std::int64_t covered = 0;
  for (const auto& [first, end] : ranges) {
    if (first > covered) break;
    covered = std::max(covered, end);
  }
  if (covered < shards[0].trials) {
    std::int64_t gap_end = shards[0].trials;
    for (const auto& [first, end] : ranges)
      if (first > covered) {
        gap_end = first;
        break;
      }
    throw InputError("merge: trials " + std::to_string(covered) + ".." +
                     std::to_string(gap_end - 1) + " of the campaign's " +
                     std::to_string(shards[0].trials) +
                     " are in no shard given; expected shards covering every trial");
  }
  if (fs::exists(results_database_path(out_dir)))
    throw InputError("--out " + out_dir + ": already holds a campaign (" +
                     results_database_path(out_dir) + "); expected a new directory to merge into");
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error || !fs::is_directory(out_dir))
    throw InvalidSetting("out", out_dir, "a directory that can be created");
  auto lock = std::make_shared<CampaignLock>(out_dir, "--out");
  if (fs::exists(results_database_path(out_dir)))
    throw InputError("--out " + out_dir + ": another merge created a campaign here meanwhile");
  MergeSummary summary;
  summary.database = results_database_path(out_dir);
  summary.shards = inputs.size();
  CampaignRecord merged = shards[0];
  merged.shard_index = 0;
  merged.shard_count = 1;
  for (const CampaignRecord& c : shards) {
    merged.first_trial = std::min(merged.first_trial, c.first_trial);
    merged.end_trial = std::max(merged.end_trial, c.end_trial);
    merged.started_at = std::min(merged.started_at, c.started_at);
  }
  std::string finished = shards[0].finished_at;
  for (const CampaignRecord& c : shards) finished = std::max(finished, c.finished_at);
  ResultStore store = ResultStore::create(summary.database, merged);
  try {
    for (const std::string& dir : inputs) store.append_from(results_database_path(dir));
    store.set_finished(finished);
  } catch (...) {
    fs::remove(summary.database);
    throw;
  }
  summary.lock = std::move(lock);
  summary.first_trial = merged.first_trial;
  summary.end_trial = merged.end_trial;
  return summary;
}

}  // namespace hinfmc::study
