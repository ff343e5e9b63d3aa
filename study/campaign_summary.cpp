#include "study/campaign_summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

  // One pass over the stored design list: the designs, and what coverage is judged against.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double covered_L_phi = nan;
  if (!c.design_json.empty()) {
    for (const auto& d : vocabulary::OrderedJson::parse(c.design_json)) {
      if (d.contains("coverage")) {
        covered_L_phi = d["coverage"].value("L_phi", nan);
      } else if (!d.contains("calibration")) {
        summary.design.push_back(
            {d.value("phi_gain", 0.0), d.value("formulation", ""),
             d.contains("gamma") && d["gamma"].is_number() ? d["gamma"].get<double>() : nan,
             d.value("certified", false), d.value("plant", ""), d.value("scenario", ""),
             d.value("measurement", "full"),
             d.contains("L_phi") && d["L_phi"].is_number() ? d["L_phi"].get<double>() : nan});
      }
    }
  }

  const auto comparisons = vocabulary::comparisons_of(info.estimators);
  const std::vector<vocabulary::Case> cases = results.cases();
  for (const vocabulary::Case& where : cases) {
    for (vocabulary::EstimatorId estimator : info.estimators)
      for (int state = 1; state <= sim::kStates; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
          // A convergence time "never" (+∞) is counted beside the statistics of the others.
          std::vector<double> values = results.metric_values(where, estimator, state, m.id);
          const auto finite_end = std::stable_partition(values.begin(), values.end(),
                                                        [](double v) { return std::isfinite(v); });
          const auto infinite = static_cast<std::int64_t>(values.end() - finite_end);
          values.erase(finite_end, values.end());
          summary.groups.push_back(
              {where, estimator, state, m.id, statistics::summarize(values), infinite});
        }
    // Holm's family: every comparison × state of this case on the headline metric.
    const std::size_t family_start = summary.paired.size();
    for (const auto& [estimator, reference] : comparisons)
      for (int state = 1; state <= sim::kStates; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
          const auto [a, b] = results.paired_values(where, estimator, reference, state, m.id);
          summary.paired.push_back({where, estimator, reference, state, m.id,
                                    statistics::compare_paired(a, b, m.better)});
        }
    std::vector<std::size_t> family;
    std::vector<double> p_values;
    for (std::size_t i = family_start; i < summary.paired.size(); ++i)
      if (summary.paired[i].metric == vocabulary::kHeadlineMetric) {
        family.push_back(i);
        p_values.push_back(summary.paired[i].comparison.wilcoxon_p);
      }
    const std::vector<double> adjusted = statistics::holm_adjust(p_values);
    for (std::size_t k = 0; k < family.size(); ++k) summary.paired[family[k]].holm_p = adjusted[k];
  }
  summary.failed_trials = results.failed_trials();
  summary.failure_reasons = results.failure_reasons();
  summary.diverged = results.divergence_counts(cases, info.estimators);
  summary.coverage = results.coverage(cases);
  for (vocabulary::CoverageCount& count : summary.coverage) {
    // Each trial is judged against its own design's L_φ (TrialSetup::certified_L_phi): the
    // design of the case's measurement (of the case itself when calibrated); without an H∞
    // design, the campaign's declared L_φ.
    count.L_phi = covered_L_phi;
    for (const vocabulary::DesignInfo& d : summary.design)
      if (d.measurement == count.where.measurement &&
          (d.scenario.empty() ||
           (d.plant == count.where.plant && d.scenario == count.where.scenario)))
        count.L_phi = d.L_phi;
    if (count.covered == 0 || count.covered == count.trials) continue;  // nothing to split
    for (vocabulary::EstimatorId estimator : info.estimators)
      for (int state = 1; state <= sim::kStates; ++state) {
        auto side = [&](bool covered) {
          std::vector<double> v = results.metric_values_by_coverage(
              count.where, estimator, state, vocabulary::kHeadlineMetric, covered);
          return statistics::summarize(std::move(v));
        };
        summary.coverage_split.push_back({count.where, estimator, state, side(true), side(false)});
      }
  }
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
