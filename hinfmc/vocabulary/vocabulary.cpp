#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hinfmc/vocabulary/campaign_summary.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"
#include "hinfmc/vocabulary/metric_table.hpp"
#include "hinfmc/vocabulary/number_format.hpp"
#include "hinfmc/vocabulary/series.hpp"
#include "hinfmc/vocabulary/trial_rows.hpp"

namespace hinfmc::vocabulary {

const EstimatorInfo& info(EstimatorId id) {
  return kEstimators[index_of(id)];
}

std::optional<EstimatorId> find_estimator(const std::string& name) {
  for (const EstimatorInfo& e : kEstimators)
    if (name == e.name) return e.id;
  return std::nullopt;
}

std::string estimator_names() {
  std::string names;
  for (const EstimatorInfo& e : kEstimators)
    names += (names.empty() ? "" : ", ") + std::string(e.name);
  return names;
}

std::vector<EstimatorId> all_estimators() {
  std::vector<EstimatorId> ids;
  for (const EstimatorInfo& e : kEstimators) ids.push_back(e.id);
  return ids;
}

std::vector<EstimatorId> default_estimators() {
  return {EstimatorId::Hinf, EstimatorId::Ekf, EstimatorId::Ukf, EstimatorId::Direct};
}

std::vector<std::string> names_of(const std::vector<EstimatorId>& estimators) {
  std::vector<std::string> names;
  for (EstimatorId e : estimators) names.push_back(info(e).name);
  return names;
}

const MetricInfo& info(MetricId id) {
  return kMetrics[index_of(id)];
}

std::optional<MetricId> find_metric(const std::string& name) {
  for (const MetricInfo& m : kMetrics)
    if (name == m.name) return m.id;
  return std::nullopt;
}

const std::vector<std::string>& series_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> names{"t"};
    for (int j = 1; j <= kSeriesStates; ++j) names.push_back("x" + std::to_string(j));
    for (const EstimatorInfo& e : kEstimators)
      for (int j = 1; j <= kSeriesStates; ++j)
        names.push_back(std::string(e.name) + "_x" + std::to_string(j));
    return names;
  }();
  return columns;
}

std::string full_precision(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

nlohmann::ordered_json json_number(double value) {
  return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
}

namespace {

/// A summary entry of a case, with its sweep point in a sweep campaign (a plain campaign's
/// summary.json has no sweep_point keys).
nlohmann::ordered_json with_point(nlohmann::ordered_json entry, const Case& where) {
  if (where.sweep_point != Case::kNoSweep) entry["sweep_point"] = where.sweep_point;
  return entry;
}

}  // namespace

std::string TrialRow::label() const {
  std::string text =
      "trial " + std::to_string(trial) + " " + plant + "/" + scenario + "/" + measurement;
  if (sweep_point >= 0) text += "/point-" + std::to_string(sweep_point);
  if (estimator) text += " " + std::string(info(*estimator).name) + " x" + std::to_string(state);
  return text;
}

std::string csv_header(bool swept) {
  std::string header =
      std::string(swept ? "sweep_point," : "") +
      "trial,plant,scenario,measurement,status,payload,delta_a_norm,uncertainty_norm,covered,"
      "l2_gain,estimator,state";
  for (const MetricInfo& m : kMetrics) header += "," + std::string(m.name);
  return header + "," + kDivergedColumn + "," + kDivergedAtColumn;
}

std::string csv_line(const TrialRow& r, bool swept) {
  const bool has_metrics = r.estimator.has_value();
  const bool ok = r.status == "ok";
  std::string line = (swept ? std::to_string(r.sweep_point) + ',' : std::string()) +
                     std::to_string(r.trial) + ',' + r.plant + ',' + r.scenario + ',' +
                     r.measurement + ',' + r.status + ',' + full_precision(r.payload) + ',' +
                     full_precision(r.delta_a_norm) + ',' + full_precision(r.uncertainty_norm) +
                     ',' + (ok ? std::to_string(r.covered) : std::string()) + ',' +
                     full_precision(r.l2_gain) + ',' +
                     (has_metrics ? std::string(info(*r.estimator).name) : std::string()) + ',' +
                     (has_metrics ? std::to_string(r.state) : std::string()) + ',';
  for (double v : r.values) line += full_precision(v) + ',';
  line += (has_metrics ? std::to_string(r.diverged) : std::string()) + ',';
  return line + full_precision(r.diverged_at);
}

std::string to_csv(const std::vector<TrialRow>& rows) {
  const bool swept = !rows.empty() && rows.front().sweep_point >= 0;
  std::string csv = csv_header(swept) + "\n";
  for (const TrialRow& row : rows) csv += csv_line(row, swept) + "\n";
  return csv;
}

SummaryIndex::SummaryIndex(const CampaignSummary& summary) {
  for (const GroupCell& g : summary.groups)
    groups_.emplace(Key{g.where.plant, g.where.scenario, g.where.measurement, g.where.sweep_point,
                        static_cast<int>(g.estimator), -1, g.state, static_cast<int>(g.metric)},
                    &g);
  for (const PairedCell& p : summary.paired)
    pairs_.emplace(Key{p.where.plant, p.where.scenario, p.where.measurement, p.where.sweep_point,
                       static_cast<int>(p.estimator), static_cast<int>(p.reference), p.state,
                       static_cast<int>(p.metric)},
                   &p);
}

const GroupCell* SummaryIndex::group(const Case& where, EstimatorId estimator, int state,
                                     MetricId metric) const {
  const auto found =
      groups_.find(Key{where.plant, where.scenario, where.measurement, where.sweep_point,
                       static_cast<int>(estimator), -1, state, static_cast<int>(metric)});
  return found == groups_.end() ? nullptr : found->second;
}

const PairedCell* SummaryIndex::pair(const Case& where, EstimatorId estimator,
                                     EstimatorId reference, int state, MetricId metric) const {
  const auto found = pairs_.find(Key{where.plant, where.scenario, where.measurement,
                                     where.sweep_point, static_cast<int>(estimator),
                                     static_cast<int>(reference), state, static_cast<int>(metric)});
  return found == pairs_.end() ? nullptr : found->second;
}

std::vector<Case> CampaignSummary::cases() const {
  std::vector<Case> list;
  for (const GroupCell& g : groups)  // the groups of a case are contiguous: test the last first
    if ((list.empty() || !(list.back() == g.where)) &&
        std::find(list.begin(), list.end(), g.where) == list.end())
      list.push_back(g.where);
  return list;
}

std::vector<Case> CampaignSummary::sweep_curves() const {
  std::vector<Case> curves;
  for (const Case& where : cases()) {
    const Case curve = where.at_point(Case::kNoSweep);
    if (std::find(curves.begin(), curves.end(), curve) == curves.end()) curves.push_back(curve);
  }
  return curves;
}

const GroupCell* CampaignSummary::group(const Case& where, EstimatorId estimator, int state,
                                        MetricId metric) const {
  for (const GroupCell& g : groups)
    if (g.where == where && g.estimator == estimator && g.state == state && g.metric == metric)
      return &g;
  return nullptr;
}

const PairedCell* CampaignSummary::pair(const Case& where, EstimatorId estimator,
                                        EstimatorId reference, int state, MetricId metric) const {
  for (const PairedCell& p : paired)
    if (p.where == where && p.estimator == estimator && p.reference == reference &&
        p.state == state && p.metric == metric)
      return &p;
  return nullptr;
}

std::vector<std::pair<EstimatorId, EstimatorId>> comparisons_of(
    const std::vector<EstimatorId>& estimators) {
  std::vector<std::pair<EstimatorId, EstimatorId>> list;
  for (std::size_t k = 1; k < estimators.size(); ++k)
    list.emplace_back(estimators[0], estimators[k]);
  // Every other estimator against the trivial baseline, so that losing to it is measured
  // (and reported) for each, not only for the first.
  const bool baseline_runs =
      std::find(estimators.begin(), estimators.end(), kBaselineEstimator) != estimators.end();
  if (baseline_runs && estimators[0] != kBaselineEstimator)
    for (std::size_t k = 1; k < estimators.size(); ++k)
      if (estimators[k] != kBaselineEstimator) list.emplace_back(estimators[k], kBaselineEstimator);
  return list;
}

std::vector<std::pair<EstimatorId, EstimatorId>> CampaignSummary::comparisons() const {
  return comparisons_of(campaign.estimators);
}

namespace {

OrderedJson campaign_json(const CampaignInfo& c) {
  const OrderedJson estimators = names_of(c.estimators);
  return {
      {"name", c.name},
      {"seed", c.seed},
      {"trials", c.trials},
      {"shard", std::to_string(c.shard_index) + "/" + std::to_string(c.shard_count)},
      {"trial_range", {c.first_trial, c.end_trial}},
      {"trials_stored", c.trials_stored},
      {"version", c.version},
      {"started_at", c.started_at},
      {"finished_at", c.finished_at.empty() ? OrderedJson(nullptr) : OrderedJson(c.finished_at)},
      {"config_source", c.config_source},
      {"estimators", estimators},
      {"margin", c.margin},
      {"config", c.config}};
}

OrderedJson design_json(const std::vector<DesignInfo>& designs) {
  OrderedJson design = OrderedJson::array();
  for (const DesignInfo& d : designs) {
    OrderedJson entry = {{"phi_gain", d.phi_gain},        {"formulation", d.formulation},
                         {"gamma", json_number(d.gamma)}, {"certified", d.certified},
                         {"measurement", d.measurement},  {"L_phi", json_number(d.L_phi)}};
    entry["uncertainty_set"] = d.certifies_L_phi() ? "certified" : "declared";
    entry["current_form_bound"] = json_number(d.current_form_bound);
    if (!d.scenario.empty()) {
      entry["plant"] = d.plant;
      entry["scenario"] = d.scenario;
    }
    if (d.sweep_point != Case::kNoSweep) entry["sweep_point"] = d.sweep_point;
    design.push_back(entry);
  }
  return design;
}

/// A summary entry's opening keys: its case (without the sweep point, which comes last).
/// Entries are built key by key in place: an initializer list would copy every value once
/// more, which a sweep's 10⁵ cells make a second of the summary's time.
OrderedJson case_entry(const Case& where) {
  OrderedJson entry = OrderedJson::object();
  entry["plant"] = where.plant;
  entry["scenario"] = where.scenario;
  entry["measurement"] = where.measurement;
  return entry;
}

OrderedJson groups_json(const std::vector<GroupCell>& cells) {
  OrderedJson groups = OrderedJson::array();
  for (const GroupCell& g : cells) {
    const statistics::Summary& st = g.stats;
    OrderedJson entry = case_entry(g.where);
    entry["estimator"] = info(g.estimator).name;
    entry["state"] = g.state;
    entry["metric"] = info(g.metric).name;
    entry["n"] = st.n;
    entry["infinite"] = g.infinite;
    entry["mean"] = json_number(st.mean);
    entry["std"] = json_number(st.std);
    entry["ci95"] = json_number(st.ci95);
    entry["min"] = json_number(st.min);
    entry["p05"] = json_number(st.p05);
    entry["median"] = json_number(st.median);
    // null when half or more are censored ("never"): a median not reached within the horizon.
    entry["survival_median"] = json_number(g.survival_median);
    entry["p95"] = json_number(st.p95);
    entry["max"] = json_number(st.max);
    groups.push_back(with_point(std::move(entry), g.where));
  }
  return groups;
}

}  // namespace

const char* to_string(statistics::MarginVerdict verdict) {
  switch (verdict) {
    case statistics::MarginVerdict::Better:
      return "better";
    case statistics::MarginVerdict::Worse:
      return "worse";
    case statistics::MarginVerdict::Equivalent:
      return "equivalent";
    case statistics::MarginVerdict::Inconclusive:
      return "inconclusive";
    case statistics::MarginVerdict::Undefined:
      break;
  }
  return "undefined";
}

namespace {

OrderedJson paired_json(const std::vector<PairedCell>& cells) {
  OrderedJson paired = OrderedJson::array();
  for (const PairedCell& p : cells) {
    const statistics::PairedComparison& cmp = p.comparison;
    OrderedJson entry = case_entry(p.where);
    entry["estimator"] = info(p.estimator).name;
    entry["reference"] = info(p.reference).name;
    entry["state"] = p.state;
    entry["metric"] = info(p.metric).name;
    entry["n"] = cmp.n;
    entry["mean_diff"] = json_number(cmp.mean_diff);
    entry["ci95"] = json_number(cmp.ci95);
    entry["win_rate"] = json_number(cmp.win_rate);
    entry["wilcoxon_p"] = json_number(cmp.wilcoxon_p);
    entry["wilcoxon_exact"] = cmp.wilcoxon_exact;
    entry["holm_p"] = json_number(p.holm_p);
    if (p.metric == kHeadlineMetric) {
      entry["ratio"] = json_number(p.ratio.ratio);
      entry["ratio_ci95"] = {json_number(p.ratio.lo), json_number(p.ratio.hi)};
      entry["tost_p"] = json_number(p.ratio.tost_p);
      entry["verdict"] = to_string(p.verdict);
    }
    paired.push_back(with_point(std::move(entry), p.where));
  }
  return paired;
}

OrderedJson failures_json(const CampaignSummary& s) {
  OrderedJson reasons = OrderedJson::array();
  for (const FailureReason& r : s.failure_reasons)
    reasons.push_back(with_point({{"plant", r.where.plant},
                                  {"scenario", r.where.scenario},
                                  {"measurement", r.where.measurement},
                                  {"reason", r.reason},
                                  {"count", r.count},
                                  {"first_trial", r.first_trial}},
                                 r.where));
  OrderedJson diverged = OrderedJson::array();
  for (const DivergenceCount& d : s.diverged)
    diverged.push_back(with_point({{"plant", d.where.plant},
                                   {"scenario", d.where.scenario},
                                   {"measurement", d.where.measurement},
                                   {"estimator", info(d.estimator).name},
                                   {"diverged_trials", d.trials}},
                                  d.where));
  return {{"failed_trials", s.failed_trials}, {"reasons", reasons}, {"diverged", diverged}};
}

OrderedJson coverage_json(const std::vector<CoverageCount>& counts) {
  OrderedJson coverage = OrderedJson::array();
  for (const CoverageCount& count : counts)
    coverage.push_back(
        with_point({{"plant", count.where.plant},
                    {"scenario", count.where.scenario},
                    {"measurement", count.where.measurement},
                    {"trials", count.trials},
                    {"covered", count.covered},
                    {"L_phi", json_number(count.L_phi)},
                    {"uncertainty_set", count.certified_set ? "certified" : "declared"},
                    {"current_form_bound", json_number(count.current_form_bound)},
                    {"max_uncertainty", json_number(count.max_uncertainty)}},
                   count.where));
  return coverage;
}

/// The short form of a summary that the coverage split prints for each side.
OrderedJson brief_stats_json(const statistics::Summary& st) {
  return OrderedJson{{"n", st.n},
                     {"mean", json_number(st.mean)},
                     {"ci95", json_number(st.ci95)},
                     {"median", json_number(st.median)}};
}

OrderedJson coverage_split_json(const std::vector<CoverageSplit>& cells) {
  OrderedJson split = OrderedJson::array();
  for (const CoverageSplit& cell : cells)
    split.push_back(with_point({{"plant", cell.where.plant},
                                {"scenario", cell.where.scenario},
                                {"measurement", cell.where.measurement},
                                {"estimator", info(cell.estimator).name},
                                {"state", cell.state},
                                {"metric", info(kHeadlineMetric).name},
                                {"covered", brief_stats_json(cell.covered)},
                                {"not_covered", brief_stats_json(cell.not_covered)}},
                               cell.where));
  return split;
}

OrderedJson sweep_json(const SweepInfo& sweep) {
  OrderedJson axes = OrderedJson::array();
  for (const SweepAxis& axis : sweep.axes)
    axes.push_back({{"key", axis.key}, {"scale", axis.scale}});
  OrderedJson points = OrderedJson::array();
  for (const SweepPoint& p : sweep.points)
    points.push_back(
        {{"sweep_point", p.index},
         {"values", p.values},
         {"infeasible", p.infeasible.empty() ? OrderedJson(nullptr) : OrderedJson(p.infeasible)}});
  OrderedJson crossovers = OrderedJson::array();
  for (const Crossover& crossover : sweep.crossovers)
    crossovers.push_back({{"plant", crossover.where.plant},
                          {"scenario", crossover.where.scenario},
                          {"measurement", crossover.where.measurement},
                          {"estimator", info(crossover.estimator).name},
                          {"reference", info(crossover.reference).name},
                          {"state", crossover.state},
                          {"metric", info(kHeadlineMetric).name},
                          {"at", crossover.at},
                          {"interval", {crossover.lo, crossover.hi}},
                          {"open", {crossover.lo_open, crossover.hi_open}},
                          {"better_below", info(crossover.better_below).name},
                          {"better_above", info(crossover.better_above).name}});
  return {{"axes", axes}, {"points", points}, {"crossovers", crossovers}};
}

}  // namespace

OrderedJson to_json(const CampaignSummary& s) {
  OrderedJson summary;
  summary["campaign"] = campaign_json(s.campaign);
  summary["design"] = design_json(s.design);
  summary["groups"] = groups_json(s.groups);
  summary["paired"] = paired_json(s.paired);
  summary["failures"] = failures_json(s);
  summary["coverage"] = coverage_json(s.coverage);
  summary["coverage_split"] = coverage_split_json(s.coverage_split);
  if (s.sweep.active()) summary["sweep"] = sweep_json(s.sweep);
  return summary;
}

}  // namespace hinfmc::vocabulary
