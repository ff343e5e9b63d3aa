#include "study/campaign_summary.hpp"

#include <nlohmann/json.hpp>

#include "statistics/statistics.hpp"
#include "study/output.hpp"

namespace hinfmc::study {

vocabulary::CampaignSummary summarize_campaign(const ResultReader& results) {
  const CampaignRecord c = results.campaign();
  vocabulary::CampaignSummary summary;
  vocabulary::CampaignInfo& info = summary.campaign;
  info.name = c.name;
  info.seed = c.seed;
  info.trials = c.trials;
  info.shard_index = c.shard_index;
  info.shard_count = c.shard_count;
  info.first_trial = c.first_trial;
  info.end_trial = c.end_trial;
  info.trials_stored = results.trials_stored();
  info.version = c.version;
  info.started_at = c.started_at;
  info.finished_at = c.finished_at;
  info.config_source = c.config_source;
  info.config = vocabulary::OrderedJson::parse(c.config_json);
  info.estimators = results.estimators();

  if (!c.design_json.empty())
    for (const auto& d : vocabulary::OrderedJson::parse(c.design_json))
      if (!d.contains("calibration"))
        summary.design.push_back({d.value("phi_gain", 0.0), d.value("formulation", ""),
                                  d.contains("gamma") && d["gamma"].is_number()
                                      ? d["gamma"].get<double>()
                                      : std::numeric_limits<double>::quiet_NaN(),
                                  d.value("certified", false), d.value("plant", ""),
                                  d.value("scenario", "")});

  const auto comparisons = vocabulary::comparisons_of(info.estimators);
  const std::vector<vocabulary::Case> cases = results.cases();
  for (const vocabulary::Case& where : cases) {
    for (vocabulary::EstimatorId estimator : info.estimators)
      for (int state = 1; state <= sim::kStates; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
          summary.groups.push_back(
              {where, estimator, state, m.id,
               statistics::summarize(results.metric_values(where, estimator, state, m.id))});
    for (const auto& [estimator, reference] : comparisons)
      for (int state = 1; state <= sim::kStates; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
          const auto [a, b] = results.paired_values(where, estimator, reference, state, m.id);
          summary.paired.push_back({where, estimator, reference, state, m.id,
                                    statistics::compare_paired(a, b, m.better)});
        }
  }
  summary.failed_trials = results.failed_trials();
  summary.failure_reasons = results.failure_reasons();
  summary.diverged = results.divergence_counts(cases, info.estimators);
  return summary;
}

vocabulary::CampaignSummary write_summary(const std::string& dir) {
  const ResultReader results = ResultReader::open_directory(dir);
  vocabulary::CampaignSummary summary = summarize_campaign(results);
  write_file_atomically(dir + "/summary.json", vocabulary::to_json(summary).dump(2) + "\n",
                        "summary");
  return summary;
}

}  // namespace hinfmc::study
