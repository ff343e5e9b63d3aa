#pragma once
// What the engine moves and the store keeps: a trial record (one trial index on one plant
// and scenario, with its result) and the campaign row. Plain values; no storage here.
#include <cstdint>
#include <string>
#include <vector>

#include "hinfmc/model/trial.hpp"
#include "hinfmc/vocabulary/series.hpp"

namespace hinfmc::study {

/// One row of `trials` with its metrics: a trial index on one plant, scenario and
/// measurement configuration.
struct TrialRecord {
  std::int64_t trial = 0;
  std::string plant, scenario, measurement;
  std::int64_t sweep_point = -1;  ///< the sweep point, -1 in a plain campaign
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
  /// A JSON array: the certified synthesis results, one per Φ gain (fixed tuning) or per
  /// case (calibrated H∞, with "plant", "scenario", "tuning"), then one
  /// {"calibration": {...}} record per calibrated case (model/calibration.hpp).
  std::string design_json;
};

}  // namespace hinfmc::study
