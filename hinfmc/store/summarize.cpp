#include "hinfmc/store/summarize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "hinfmc/base/output.hpp"
#include "hinfmc/statistics/statistics.hpp"
#include "hinfmc/vocabulary/name_rule.hpp"

namespace hinfmc::study {

namespace {

/// The sweep's axes and points from the stored configuration, and the crossovers of every
/// compared pair along a 1-D sweep (on the headline metric's paired differences).
void summarize_sweep(const vocabulary::OrderedJson& config,
                     const std::map<std::int64_t, std::string>& infeasible,
                     vocabulary::CampaignSummary& summary) {
  if (!config.contains("sweep")) return;
  vocabulary::SweepInfo& sweep = summary.sweep;
  std::vector<std::vector<double>> axis_values;
  for (const auto& axis : config["sweep"]) {
    sweep.axes.push_back({axis.value("key", ""), axis.value("scale", "linear")});
    const vocabulary::SweepAxis& read = sweep.axes.back();
    if (!vocabulary::is_valid_name(read.key) || (read.scale != "linear" && read.scale != "log"))
      throw InputError("the stored sweep axis '" + vocabulary::printable(read.key) + "' (scale '" +
                       vocabulary::printable(read.scale) +
                       "') is not one hinfmc writes: a key of " + vocabulary::name_rule() +
                       ", scale linear or log");
    axis_values.push_back(axis.at("values").get<std::vector<double>>());
  }
  std::int64_t points = 1;
  for (const auto& values : axis_values) points *= static_cast<std::int64_t>(values.size());
  for (std::int64_t point = 0; point < points; ++point) {
    vocabulary::SweepPoint p;
    p.index = point;
    p.values.resize(axis_values.size());
    std::int64_t rest = point;
    for (std::size_t a = axis_values.size(); a-- > 0;) {
      const auto n = static_cast<std::int64_t>(axis_values[a].size());
      p.values[a] = axis_values[a][static_cast<std::size_t>(rest % n)];
      rest /= n;
    }
    const auto reason = infeasible.find(point);
    if (reason != infeasible.end()) p.infeasible = reason->second;
    sweep.points.push_back(p);
  }
  if (axis_values.size() != 1) return;  // a 2-D sweep is read from its maps
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const vocabulary::SummaryIndex index(summary);
  for (const vocabulary::Case& curve : summary.sweep_curves())
    for (const auto& [a, b] : vocabulary::comparisons_of(summary.campaign.estimators))
      for (int state = 1; state <= sim::kStates; ++state) {
        std::vector<double> d, h;
        for (const vocabulary::SweepPoint& p : sweep.points) {
          const vocabulary::PairedCell* cell =
              index.pair(curve.at_point(p.index), a, b, state, vocabulary::kHeadlineMetric);
          d.push_back(cell ? cell->comparison.mean_diff : nan);
          h.push_back(cell ? cell->comparison.ci95 : nan);
        }
        const bool lower_better =
            vocabulary::info(vocabulary::kHeadlineMetric).better == statistics::Better::Lower;
        for (const statistics::Crossing& crossing :
             statistics::find_crossings(axis_values[0], d, h, sweep.axes[0].scale == "log")) {
          const bool a_below = crossing.negative_below == lower_better;
          sweep.crossovers.push_back({curve, a, b, state, crossing.at, crossing.lo, crossing.hi,
                                      crossing.lo_open, crossing.hi_open, a_below ? a : b,
                                      a_below ? b : a});
        }
      }
}

/// What the stored design list says besides the designs, per sweep point: the L_φ that
/// coverage is judged against, and why a point has no design.
struct DesignContext {
  std::map<std::int64_t, double> covered_L_phi;
  std::map<std::int64_t, std::string> infeasible;
};

/// The campaign's record as stored, except its configuration and estimators (parsed JSON).
vocabulary::CampaignInfo campaign_info(const CampaignRecord& c, const ResultReader& results) {
  vocabulary::CampaignInfo info;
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
  return info;
}

/// One pass over the stored design list: the designs, and what coverage is judged against.
DesignContext read_designs(const std::string& design_json, const ResultReader& results,
                           std::vector<vocabulary::DesignInfo>& designs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr std::int64_t kNoSweep = vocabulary::Case::kNoSweep;
  DesignContext context;
  if (design_json.empty()) return context;
  for (const auto& d : vocabulary::OrderedJson::parse(design_json)) {
    const std::int64_t point = d.value("sweep_point", kNoSweep);
    if (d.contains("coverage")) {
      context.covered_L_phi[point] = d["coverage"].value("L_phi", nan);
    } else if (d.contains("infeasible")) {
      context.infeasible[point] = d.value("infeasible", "");
    } else if (!d.contains("calibration")) {
      for (const char* field : {"plant", "scenario", "measurement", "formulation"})
        if (const std::string value = d.value(field, "");
            !value.empty() && !vocabulary::is_valid_name(value))
          throw InputError(results.path() + ": campaign.design_json holds the " + field + " '" +
                           vocabulary::printable(value) +
                           "', not a name hinfmc writes; a damaged or edited database");
      designs.push_back(
          {d.value("phi_gain", 0.0), d.value("formulation", ""),
           d.contains("gamma") && d["gamma"].is_number() ? d["gamma"].get<double>() : nan,
           d.value("certified", false), d.value("plant", ""), d.value("scenario", ""),
           d.value("measurement", "full"),
           d.contains("L_phi") && d["L_phi"].is_number() ? d["L_phi"].get<double>() : nan, point,
           d.contains("current_form_bound") && d["current_form_bound"].is_number()
               ? d["current_form_bound"].get<double>()
               : nan});
    }
  }
  return context;
}

/// The configuration, estimators and designs, parsed from the stored JSON.
DesignContext read_stored_json(const CampaignRecord& c, const ResultReader& results,
                               vocabulary::CampaignSummary& summary) {
  // The stored JSON is hinfmc's; a damaged or edited database is named, not an internal
  // error.
  try {
    summary.campaign.config = vocabulary::OrderedJson::parse(c.config_json);
    const vocabulary::OrderedJson& metrics = summary.campaign.config.contains("metrics")
                                                 ? summary.campaign.config["metrics"]
                                                 : vocabulary::OrderedJson::object();
    const vocabulary::OrderedJson& margin =
        metrics.is_object() && metrics.contains("margin") ? metrics["margin"] : nullptr;
    if (margin.is_number()) summary.campaign.margin = margin.get<double>();
    if (!(summary.campaign.margin > 0 && summary.campaign.margin <= 0.5))
      throw InputError(results.path() +
                       ": campaign.config_json holds metrics.margin = " + margin.dump() +
                       ", not a margin within (0, 0.5]; a damaged or edited "
                       "database");
    summary.campaign.estimators = results.estimators();
    return read_designs(c.design_json, results, summary.design);
  } catch (const nlohmann::json::exception& error) {
    throw InputError(results.path() +
                     ": its stored campaign JSON does not have the fields "
                     "hinfmc writes (" +
                     error.what() + "); a damaged or edited database");
  }
}

/// A case's metric rows held in memory at most (about 80 bytes a row): a case up to this many
/// is read in one query, a larger one a cell at a time, so memory stays that of one case, or
/// of one cell however many trials a case has.
constexpr std::int64_t kCaseRowsInMemory = 250000;

/// The values of one case's cells, from one query for the whole case or one query per cell
/// (above kCaseRowsInMemory): the same values in the same trial order either way.
class CaseCells {
 public:
  CaseCells(const ResultReader& results, const vocabulary::Case& where, std::int64_t rows)
      : results_(results), where_(where), in_memory_(rows <= kCaseRowsInMemory) {
    if (!in_memory_) return;
    // In estimator, state, trial order: each cell's rows arrive together, in trial order.
    for (ResultReader::CaseMetricRow& row : results.case_metrics(where))
      cells_[{row.estimator, row.state}].push_back(std::move(row));
  }

  /// The trials in which `estimator` diverged (divergence_counts()).
  std::int64_t diverged_trials(vocabulary::EstimatorId estimator) const {
    if (!in_memory_) return results_.divergence_counts({where_}, {estimator}).front().trials;
    std::set<std::int64_t> trials;
    for (int state = 1; state <= sim::kStates; ++state)
      for (const ResultReader::CaseMetricRow& row : cell(estimator, state))
        if (row.diverged) trials.insert(row.trial);
    return static_cast<std::int64_t>(trials.size());
  }

  /// The defined values of one cell, in trial order (metric_values()).
  std::vector<double> values(vocabulary::EstimatorId estimator, int state,
                             vocabulary::MetricId metric) const {
    if (!in_memory_) return results_.metric_values(where_, estimator, state, metric);
    std::vector<double> out;
    for (const ResultReader::CaseMetricRow& row : cell(estimator, state))
      if (const double v = row.values[vocabulary::index_of(metric)]; !std::isnan(v))
        out.push_back(v);
    return out;
  }

  /// The defined values of the trials inside (or outside) the certified set.
  std::vector<double> values_by_coverage(vocabulary::EstimatorId estimator, int state,
                                         vocabulary::MetricId metric, bool covered) const {
    if (!in_memory_)
      return results_.metric_values_by_coverage(where_, estimator, state, metric, covered);
    std::vector<double> out;
    for (const ResultReader::CaseMetricRow& row : cell(estimator, state))
      if (const double v = row.values[vocabulary::index_of(metric)];
          row.covered == covered && !std::isnan(v))
        out.push_back(v);
    return out;
  }

  /// One metric of two estimators on the trials both ran, in trial order (paired_values()).
  std::pair<std::vector<double>, std::vector<double>> paired(vocabulary::EstimatorId a,
                                                             vocabulary::EstimatorId b, int state,
                                                             vocabulary::MetricId metric) const {
    if (!in_memory_) return results_.paired_values(where_, a, b, state, metric);
    const auto& rows_a = cell(a, state);
    const auto& rows_b = cell(b, state);
    const std::size_t m = vocabulary::index_of(metric);
    std::pair<std::vector<double>, std::vector<double>> out;
    for (std::size_t i = 0, j = 0; i < rows_a.size() && j < rows_b.size();) {
      if (rows_a[i].trial < rows_b[j].trial) {
        ++i;
      } else if (rows_b[j].trial < rows_a[i].trial) {
        ++j;
      } else {
        out.first.push_back(rows_a[i++].values[m]);
        out.second.push_back(rows_b[j++].values[m]);
      }
    }
    return out;
  }

 private:
  const std::vector<ResultReader::CaseMetricRow>& cell(vocabulary::EstimatorId estimator,
                                                       int state) const {
    static const std::vector<ResultReader::CaseMetricRow> kNone;
    const auto found = cells_.find({estimator, state});
    return found == cells_.end() ? kNone : found->second;
  }

  const ResultReader& results_;
  vocabulary::Case where_;
  bool in_memory_;
  std::map<std::pair<vocabulary::EstimatorId, int>, std::vector<ResultReader::CaseMetricRow>>
      cells_;
};

/// The median of `finite` together with `censored` values at +∞ (ranked last): the middle
/// order statistic of all n, or the mean of the two middle ones when n is even, which is +∞
/// as soon as one of them is censored. `finite_median` is that median when none is.
double censored_median(std::vector<double> finite, std::int64_t censored, double finite_median) {
  if (censored == 0) return finite_median;
  const auto n = static_cast<std::int64_t>(finite.size()) + censored;
  const auto finite_count = static_cast<std::int64_t>(finite.size());
  const std::int64_t low = (n - 1) / 2, high = n / 2;  // 0-based middle ranks
  if (high >= finite_count) return std::numeric_limits<double>::infinity();
  std::sort(finite.begin(), finite.end());
  return 0.5 * (finite[static_cast<std::size_t>(low)] + finite[static_cast<std::size_t>(high)]);
}

/// The statistics of every estimator × state × metric of one case.
void summarize_groups(const CaseCells& cells, const vocabulary::Case& where,
                      vocabulary::CampaignSummary& summary) {
  for (vocabulary::EstimatorId estimator : summary.campaign.estimators)
    for (int state = 1; state <= sim::kStates; ++state)
      for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
        // A convergence time "never" (+∞) is counted beside the statistics of the others.
        std::vector<double> values = cells.values(estimator, state, m.id);
        const auto finite_end = std::stable_partition(values.begin(), values.end(),
                                                      [](double v) { return std::isfinite(v); });
        const auto infinite = static_cast<std::int64_t>(values.end() - finite_end);
        values.erase(finite_end, values.end());
        vocabulary::GroupCell cell{where,   estimator, state, m.id, statistics::summarize(values),
                                   infinite};
        cell.survival_median = censored_median(values, infinite, cell.stats.median);
        summary.groups.push_back(std::move(cell));
      }
}

/// The paired comparisons of one case, with Holm's adjustment over its family, and on the
/// headline metric the paired ratio and the verdict with the campaign's margin.
/// `diverged`: the case's diverged trials per estimator.
void summarize_paired(
    const CaseCells& cells, const vocabulary::Case& where,
    const std::vector<std::pair<vocabulary::EstimatorId, vocabulary::EstimatorId>>& comparisons,
    const std::map<vocabulary::EstimatorId, std::int64_t>& diverged_trials,
    vocabulary::CampaignSummary& summary) {
  // Holm's family: every comparison × state of this case on the headline metric.
  const std::size_t family_start = summary.paired.size();
  for (const auto& [estimator, reference] : comparisons)
    for (int state = 1; state <= sim::kStates; ++state)
      for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
        const auto [a, b] = cells.paired(estimator, reference, state, m.id);
        vocabulary::PairedCell cell{where, estimator, reference,
                                    state, m.id,      statistics::compare_paired(a, b, m.better)};
        if (m.id == vocabulary::kHeadlineMetric)
          cell.ratio = statistics::compare_ratio(a, b, summary.campaign.margin);
        summary.paired.push_back(std::move(cell));
      }
  std::vector<std::size_t> family;
  std::vector<double> p_values;
  for (std::size_t i = family_start; i < summary.paired.size(); ++i)
    if (summary.paired[i].metric == vocabulary::kHeadlineMetric) {
      family.push_back(i);
      p_values.push_back(summary.paired[i].comparison.wilcoxon_p);
    }
  const std::vector<double> adjusted = statistics::holm_adjust(p_values);
  const vocabulary::MetricInfo& headline = vocabulary::info(vocabulary::kHeadlineMetric);
  for (std::size_t k = 0; k < family.size(); ++k) {
    vocabulary::PairedCell& cell = summary.paired[family[k]];
    cell.holm_p = adjusted[k];
    // A diverged trial has no metric and drops out of the pairs: an estimator that diverged
    // where the other did not loses there, whatever its remaining trials say.
    const bool diverged = diverged_trials.at(cell.estimator) > 0;
    const bool reference_diverged = diverged_trials.at(cell.reference) > 0;
    if (diverged != reference_diverged)
      cell.verdict =
          diverged ? statistics::MarginVerdict::Worse : statistics::MarginVerdict::Better;
    else
      cell.verdict = statistics::margin_verdict(cell.ratio, cell.holm_p, cell.comparison.win_rate,
                                                summary.campaign.margin, vocabulary::kVerdictAlpha,
                                                headline.better);
  }
}

/// A case's coverage count's L_φ: what its trials are judged against.
void judge_coverage(const std::map<std::int64_t, double>& covered_L_phi,
                    const std::vector<vocabulary::DesignInfo>& designs,
                    vocabulary::CoverageCount& count) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Each trial is judged against its own design's L_φ (TrialSetup::certified_L_phi): the
  // design of the case's measurement (of the case itself when calibrated); without an H∞
  // design, the campaign's declared L_φ.
  const auto declared = covered_L_phi.find(count.where.sweep_point);
  count.L_phi = declared == covered_L_phi.end() ? nan : declared->second;
  for (const vocabulary::DesignInfo& d : designs)
    if (d.measurement == count.where.measurement && d.sweep_point == count.where.sweep_point &&
        (d.scenario.empty() ||
         (d.plant == count.where.plant && d.scenario == count.where.scenario))) {
      count.L_phi = d.L_phi;
      count.certified_set = d.certifies_L_phi();
      count.current_form_bound = d.current_form_bound;
    }
}

/// The headline metric split by coverage, where a case has trials on both sides.
void summarize_coverage_split(const CaseCells& cells, const vocabulary::CoverageCount& count,
                              vocabulary::CampaignSummary& summary) {
  if (count.covered == 0 || count.covered == count.trials) return;  // nothing to split
  for (vocabulary::EstimatorId estimator : summary.campaign.estimators)
    for (int state = 1; state <= sim::kStates; ++state) {
      auto side = [&](bool covered) {
        return statistics::summarize(
            cells.values_by_coverage(estimator, state, vocabulary::kHeadlineMetric, covered));
      };
      summary.coverage_split.push_back({count.where, estimator, state, side(true), side(false)});
    }
}

}  // namespace

vocabulary::CampaignSummary summarize_campaign(const ResultReader& results) {
  const CampaignRecord c = results.campaign();
  vocabulary::CampaignSummary summary;
  summary.campaign = campaign_info(c, results);
  const DesignContext designs = read_stored_json(c, results, summary);

  const auto comparisons = vocabulary::comparisons_of(summary.campaign.estimators);
  const std::vector<vocabulary::Case> cases = results.cases();
  summary.coverage = results.coverage(cases);  // one count per case, in the cases' order
  const auto estimators = static_cast<std::int64_t>(summary.campaign.estimators.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    vocabulary::CoverageCount& count = summary.coverage[i];
    const CaseCells cells(results, cases[i], count.trials * estimators * sim::kStates);
    std::map<vocabulary::EstimatorId, std::int64_t> diverged;
    for (vocabulary::EstimatorId e : summary.campaign.estimators) {
      diverged[e] = cells.diverged_trials(e);
      summary.diverged.push_back({cases[i], e, diverged[e]});
    }
    summarize_groups(cells, cases[i], summary);
    summarize_paired(cells, cases[i], comparisons, diverged, summary);
    judge_coverage(designs.covered_L_phi, summary.design, count);
    summarize_coverage_split(cells, count, summary);
  }
  summary.failed_trials = results.failed_trials();
  summary.failure_reasons = results.failure_reasons();
  try {
    summarize_sweep(summary.campaign.config, designs.infeasible, summary);
  } catch (const InputError& error) {
    throw InputError(results.path() + ": " + error.what() + "; a damaged or edited database");
  }
  return summary;
}

vocabulary::CampaignSummary write_summary(const std::string& dir,
                                          ResultReader::Integrity integrity) {
  const ResultReader results = ResultReader::open_directory(dir, integrity);
  vocabulary::CampaignSummary summary = summarize_campaign(results);
  write_file_atomically(dir + "/summary.json", vocabulary::to_json(summary).dump(2) + "\n",
                        "summary");
  return summary;
}

}  // namespace hinfmc::study
