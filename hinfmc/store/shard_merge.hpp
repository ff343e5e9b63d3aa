#pragma once
// Merging the finished shard databases of one campaign into one (DESIGN.md §9): the merged
// database holds exactly the rows of the unsharded run.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hinfmc::study {

class CampaignLock;

struct MergeSummary {
  std::string database;                         ///< the merged DIR/results.sqlite
  std::int64_t first_trial = 0, end_trial = 0;  ///< the trial range it holds
  std::size_t shards = 0;
  /// The merged directory's lock, held as long as a copy of this summary lives (the
  /// caller's summary and report are written under it).
  std::shared_ptr<CampaignLock> lock;
};

/// Merges the shard directories `inputs` into `out_dir`/results.sqlite:
///   read each shard's campaign row; refuse (InputError, nothing written) shards of
///   another configuration, unfinished shards, overlapping trial ranges, shards that leave
///   a trial of the campaign uncovered, and an `out_dir` that already holds a campaign;
///   create the merged database with the campaign row of the whole range, copy every
///   shard's rows in the order given, mark it finished at the latest shard's finish.
/// A failure while copying removes the half-written database.
MergeSummary merge_shards(const std::vector<std::string>& inputs, const std::string& out_dir);

}  // namespace hinfmc::study
