#include "hinfmc/engine/block_codec.hpp"

#include <nlohmann/json.hpp>

#include "hinfmc/vocabulary/metric_table.hpp"

namespace hinfmc::study {

std::vector<std::uint8_t> encode_block(const std::vector<TrialRecord>& records) {
  nlohmann::json j = nlohmann::json::array();
  for (const TrialRecord& r : records) {
    nlohmann::json outcomes = nlohmann::json::array();
    for (const EstimatorOutcome& o : r.result.outcomes) {
      nlohmann::json metrics = nlohmann::json::array();
      for (const auto& values : o.metrics.values) metrics.push_back(values);
      outcomes.push_back({{"estimator", static_cast<int>(o.estimator)},
                          {"metrics", metrics},
                          {vocabulary::kDivergedColumn, o.diverged},
                          {vocabulary::kDivergedAtColumn, o.diverged_at}});
    }
    j.push_back({{"trial", r.trial},
                 {"plant", r.plant},
                 {"scenario", r.scenario},
                 {"measurement", r.measurement},
                 {"sweep_point", r.sweep_point},
                 {"failed", r.failed},
                 {"reason", r.reason},
                 {"wall_seconds", r.wall_seconds},
                 {"payload", r.result.payload},
                 {"delta_a_norm", r.result.delta_a_norm},
                 {"uncertainty_norm", r.result.uncertainty_norm},
                 {"covered", r.result.covered},
                 {"l2_gain", r.result.l2_gain},
                 {"samples", r.result.samples},
                 {"outcomes", outcomes},
                 {"series", r.series}});
  }
  return nlohmann::json::to_cbor(j);
}

std::vector<TrialRecord> decode_block(const std::vector<std::uint8_t>& bytes) {
  const nlohmann::json j = nlohmann::json::from_cbor(bytes);
  std::vector<TrialRecord> records;
  for (const nlohmann::json& e : j) {
    TrialRecord r;
    r.trial = e["trial"];
    r.plant = e["plant"];
    r.scenario = e["scenario"];
    r.measurement = e["measurement"];
    r.sweep_point = e["sweep_point"];
    r.failed = e["failed"];
    r.reason = e["reason"];
    r.wall_seconds = e["wall_seconds"];
    r.result.payload = e["payload"];
    r.result.delta_a_norm = e["delta_a_norm"];
    r.result.uncertainty_norm = e["uncertainty_norm"];
    r.result.covered = e["covered"];
    r.result.l2_gain = e["l2_gain"];
    r.result.samples = e["samples"];
    for (const nlohmann::json& o : e["outcomes"]) {
      EstimatorOutcome outcome;
      outcome.estimator = static_cast<vocabulary::EstimatorId>(o["estimator"].get<int>());
      for (std::size_t m = 0; m < vocabulary::kMetricCount; ++m)
        outcome.metrics.values[m] = o["metrics"][m].get<std::array<double, sim::kStates>>();
      outcome.diverged = o[vocabulary::kDivergedColumn];
      outcome.diverged_at = o[vocabulary::kDivergedAtColumn];
      r.result.outcomes.push_back(outcome);
    }
    r.series = e["series"].get<std::vector<vocabulary::SeriesRow>>();
    records.push_back(std::move(r));
  }
  return records;
}

}  // namespace hinfmc::study
