#include "hinfmc/store/result_reader.hpp"

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>

#include "hinfmc/store/integrity.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"
#include "hinfmc/vocabulary/metric_table.hpp"
#include "hinfmc/vocabulary/name_rule.hpp"

namespace hinfmc::study {

namespace {

using vocabulary::EstimatorId;
using vocabulary::MetricId;

/// "m.rmse, m.nrmse, m.r2" for `alias` m.
std::string metric_columns(const std::string& alias) {
  std::string columns;
  for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
    columns += (columns.empty() ? "" : ", ") + alias + "." + m.name;
  return columns;
}

EstimatorId estimator_named(const std::string& name, const std::string& path) {
  const auto id = vocabulary::find_estimator(name);
  if (!id)
    throw InputError(path + ": unknown estimator '" + name + "' stored (expected one of " +
                     vocabulary::estimator_names() + ")");
  return *id;
}

}  // namespace

std::string ResultReader::stored_name(const std::string& value, const char* column) const {
  if (!vocabulary::is_valid_name(value))
    throw InputError(db_->path() + ": " + column + " '" + vocabulary::printable(value) +
                     "' is not a name hinfmc writes (" + vocabulary::name_rule() +
                     "); a damaged or edited database");
  return value;
}

vocabulary::Case ResultReader::stored_case(const Statement& s) const {
  return {stored_name(s.text(0), "trials.plant"), stored_name(s.text(1), "trials.scenario"),
          stored_name(s.text(2), "trials.measurement"), s.integer(3)};
}

ResultReader ResultReader::open_directory(const std::string& dir, Integrity integrity) {
  auto db = open_results_read_only(results_database_path(dir));
  if (integrity == Integrity::Verify) verify_integrity(*db);
  return ResultReader(std::move(db));
}

CampaignRecord ResultReader::campaign() const {
  Statement s(*db_,
              "SELECT name, seed, trials, shard_index, shard_count, first_trial, end_trial, "
              "config_json, config_source, config_text, version, started_at, "
              "COALESCE(finished_at, ''), COALESCE(design_json, '') FROM campaign WHERE id = 1");
  if (!s.step()) throw InputError(db_->path() + ": corrupt database (no campaign row)");
  CampaignRecord c;
  c.name = stored_name(s.text(0), "campaign.name");
  c.seed = static_cast<std::uint64_t>(s.integer(1));
  c.trials = s.integer(2);
  c.shard_index = s.integer(3);
  c.shard_count = s.integer(4);
  c.first_trial = s.integer(5);
  c.end_trial = s.integer(6);
  c.config_json = s.text(7);
  c.config_source = s.text(8);
  c.config_text = s.text(9);
  c.version = s.text(10);
  c.started_at = s.text(11);
  c.finished_at = s.text(12);
  c.design_json = s.text(13);
  // hinfmc stores a list of objects; anything else is a damaged or edited database, named
  // here for every reader rather than failing later as an internal error.
  if (!c.design_json.empty()) {
    bool list_of_objects = false;
    try {
      const nlohmann::json design = nlohmann::json::parse(c.design_json);
      list_of_objects = design.is_array();
      for (const auto& entry : design) list_of_objects = list_of_objects && entry.is_object();
    } catch (const nlohmann::json::exception&) {
    }
    if (!list_of_objects)
      throw InputError(db_->path() +
                       ": campaign.design_json is not the list of designs hinfmc stores "
                       "(a damaged or edited database)");
  }
  return c;
}

std::vector<EstimatorId> ResultReader::estimators() const {
  std::vector<EstimatorId> list;
  try {
    const nlohmann::json config = nlohmann::json::parse(campaign().config_json);
    for (const auto& name : config.at("campaign").at("estimators"))
      list.push_back(estimator_named(name.get<std::string>(), db_->path()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(db_->path() + ": corrupt campaign configuration (" + e.what() + ")");
  }
  return list;
}

std::vector<vocabulary::Case> ResultReader::cases() const {
  Statement s(*db_,
              "SELECT DISTINCT plant, scenario, measurement, sweep_point FROM trials ORDER BY "
              "plant, scenario, measurement = 'angles', measurement, sweep_point");  // C = I first
  std::vector<vocabulary::Case> list;
  while (s.step()) list.push_back(stored_case(s));
  return list;
}

TrialRanges ResultReader::completed_trials() const {
  // Streamed in index order and coalesced: memory per gap, not per stored trial.
  Statement s(*db_, "SELECT DISTINCT trial FROM trials ORDER BY trial");
  TrialRanges done;
  while (s.step()) {
    const std::int64_t trial = s.integer(0);
    done.append(trial, trial + 1);
  }
  return done;
}

std::int64_t ResultReader::trials_stored() const {
  Statement s(*db_, "SELECT COUNT(DISTINCT trial) FROM trials");
  return s.step() ? s.integer(0) : 0;
}

std::int64_t ResultReader::failed_trials() const {
  Statement s(*db_, "SELECT COUNT(*) FROM trials WHERE status = 'failed'");
  return s.step() ? s.integer(0) : 0;
}

std::vector<vocabulary::FailureReason> ResultReader::failure_reasons() const {
  Statement s(*db_,
              "SELECT plant, scenario, measurement, sweep_point, reason, COUNT(*), MIN(trial) FROM "
              "trials WHERE status = 'failed' GROUP BY plant, scenario, measurement, sweep_point, "
              "reason ORDER BY plant, scenario, measurement, sweep_point, reason");
  std::vector<vocabulary::FailureReason> list;
  while (s.step()) list.push_back({stored_case(s), s.text(4), s.integer(5), s.integer(6)});
  return list;
}

std::vector<vocabulary::DivergenceCount> ResultReader::divergence_counts(
    const std::vector<vocabulary::Case>& cases, const std::vector<EstimatorId>& estimators) const {
  Statement s(
      *db_,
      (std::string("SELECT COUNT(DISTINCT trial) FROM metrics WHERE plant = ? AND "
                   "scenario = ? AND measurement = ? AND sweep_point = ? AND estimator = ? AND ") +
       vocabulary::kDivergedColumn + " = 1")
          .c_str());
  std::vector<vocabulary::DivergenceCount> list;
  for (const vocabulary::Case& c : cases)
    for (EstimatorId e : estimators) {
      s.bind(1, c.plant);
      s.bind(2, c.scenario);
      s.bind(3, c.measurement);
      s.bind(4, c.sweep_point);
      s.bind(5, std::string(vocabulary::info(e).name));
      list.push_back({c, e, s.step() ? s.integer(0) : 0});
      s.reset();
    }
  return list;
}

std::vector<vocabulary::CoverageCount> ResultReader::coverage(
    const std::vector<vocabulary::Case>& cases) const {
  Statement s(*db_,
              "SELECT COUNT(*), COALESCE(SUM(covered), 0), MAX(uncertainty_norm) FROM trials WHERE "
              "plant = ? AND scenario = ? AND measurement = ? AND sweep_point = ? AND status = "
              "'ok'");
  std::vector<vocabulary::CoverageCount> list;
  for (const vocabulary::Case& c : cases) {
    s.bind(1, c.plant);
    s.bind(2, c.scenario);
    s.bind(3, c.measurement);
    s.bind(4, c.sweep_point);
    vocabulary::CoverageCount count{c};
    if (s.step()) {
      count.trials = s.integer(0);
      count.covered = s.integer(1);
      count.max_uncertainty = s.real(2);
    }
    list.push_back(count);
    s.reset();
  }
  return list;
}

std::vector<double> ResultReader::metric_values(const vocabulary::Case& where,
                                                EstimatorId estimator, int state,
                                                MetricId metric) const {
  const std::string column = vocabulary::info(metric).name;
  Statement s(*db_, ("SELECT " + column +
                     " FROM metrics WHERE plant = ? AND scenario = ? AND measurement = ? AND "
                     "sweep_point = ? AND estimator = ? AND state = ? AND " +
                     column + " IS NOT NULL ORDER BY trial")
                        .c_str());
  s.bind(1, where.plant);
  s.bind(2, where.scenario);
  s.bind(3, where.measurement);
  s.bind(4, where.sweep_point);
  s.bind(5, std::string(vocabulary::info(estimator).name));
  s.bind(6, static_cast<std::int64_t>(state));
  std::vector<double> values;
  while (s.step()) values.push_back(s.real(0));
  return values;
}

std::vector<double> ResultReader::metric_values_by_coverage(const vocabulary::Case& where,
                                                            EstimatorId estimator, int state,
                                                            MetricId metric, bool covered) const {
  const std::string column = "m." + std::string(vocabulary::info(metric).name);
  Statement s(*db_,
              ("SELECT " + column +
               " FROM metrics m JOIN trials t ON t.trial = m.trial AND t.plant = m.plant AND "
               "t.scenario = m.scenario AND t.measurement = m.measurement AND t.sweep_point = "
               "m.sweep_point WHERE m.plant = ? AND m.scenario = ? AND m.measurement = ? AND "
               "m.sweep_point = ? AND m.estimator = ? AND m.state = ? AND t.covered = ? AND " +
               column + " IS NOT NULL ORDER BY m.trial")
                  .c_str());
  s.bind(1, where.plant);
  s.bind(2, where.scenario);
  s.bind(3, where.measurement);
  s.bind(4, where.sweep_point);
  s.bind(5, std::string(vocabulary::info(estimator).name));
  s.bind(6, static_cast<std::int64_t>(state));
  s.bind(7, static_cast<std::int64_t>(covered));
  std::vector<double> values;
  while (s.step()) values.push_back(s.real(0));
  return values;
}

std::pair<std::vector<double>, std::vector<double>> ResultReader::paired_values(
    const vocabulary::Case& where, EstimatorId a, EstimatorId b, int state, MetricId metric) const {
  const std::string column = vocabulary::info(metric).name;
  Statement s(*db_,
              ("SELECT a." + column + ", b." + column +
               " FROM metrics a JOIN metrics b ON a.trial = b.trial AND a.plant = b.plant "
               "AND a.scenario = b.scenario AND a.measurement = b.measurement AND "
               "a.sweep_point = b.sweep_point AND a.state = b.state WHERE a.estimator = ? AND "
               "b.estimator = ? AND a.plant = ? AND a.scenario = ? AND a.measurement = ? AND "
               "a.sweep_point = ? AND a.state = ? ORDER BY a.trial")
                  .c_str());
  s.bind(1, std::string(vocabulary::info(a).name));
  s.bind(2, std::string(vocabulary::info(b).name));
  s.bind(3, where.plant);
  s.bind(4, where.scenario);
  s.bind(5, where.measurement);
  s.bind(6, where.sweep_point);
  s.bind(7, static_cast<std::int64_t>(state));
  std::pair<std::vector<double>, std::vector<double>> result;
  while (s.step()) {
    result.first.push_back(s.real(0));
    result.second.push_back(s.real(1));
  }
  return result;
}

std::vector<ResultReader::CaseMetricRow> ResultReader::case_metrics(
    const vocabulary::Case& where) const {
  const auto bind_case = [&](Statement& s) {
    s.bind(1, where.plant);
    s.bind(2, where.scenario);
    s.bind(3, where.measurement);
    s.bind(4, where.sweep_point);
  };
  // The case's trials and their coverage first (one range of the case index), rather than
  // a lookup in trials for every metric row.
  Statement trials(*db_,
                   "SELECT trial, covered FROM trials WHERE plant = ? AND scenario = ? AND "
                   "measurement = ? AND sweep_point = ? ORDER BY trial");
  bind_case(trials);
  std::vector<std::pair<std::int64_t, bool>> covered;
  while (trials.step())
    covered.emplace_back(trials.integer(0),
                         trials.type(1) != SQLITE_NULL && trials.integer(1) == 1);
  Statement s(*db_, ("SELECT estimator, state, trial, " + metric_columns("metrics") + ", " +
                     vocabulary::kDivergedColumn +
                     " FROM metrics WHERE plant = ? AND scenario = ? AND measurement = ? AND "
                     "sweep_point = ? ORDER BY estimator, state, trial")
                        .c_str());
  bind_case(s);
  std::vector<CaseMetricRow> rows;
  while (s.step()) {
    CaseMetricRow row;
    row.estimator = estimator_named(s.text(0), db_->path());
    row.state = static_cast<int>(s.integer(1));
    row.trial = s.integer(2);
    const auto trial = std::lower_bound(covered.begin(), covered.end(),
                                        std::pair<std::int64_t, bool>{row.trial, false});
    row.covered = trial != covered.end() && trial->first == row.trial && trial->second;
    for (std::size_t m = 0; m < vocabulary::kMetricCount; ++m)
      row.values[m] = s.real(static_cast<int>(3 + m));
    row.diverged = s.integer(static_cast<int>(3 + vocabulary::kMetricCount)) != 0;
    rows.push_back(row);
  }
  return rows;
}

std::vector<vocabulary::TrialRow> ResultReader::rows(const std::string& where, bool with_failed,
                                                     std::int64_t bound) const {
  Statement s(*db_,
              ("SELECT t.trial, t.plant, t.scenario, t.measurement, t.sweep_point, t.status, "
               "t.payload, "
               "t.delta_a_norm, t.uncertainty_norm, COALESCE(t.covered, 0), t.l2_gain, "
               "COALESCE(m.estimator, ''), COALESCE(m.state, 0), " +
               metric_columns("m") + ", COALESCE(m." + vocabulary::kDivergedColumn + ", 0), m." +
               vocabulary::kDivergedAtColumn + " FROM trials t " + (with_failed ? "LEFT " : "") +
               "JOIN metrics m ON m.trial = t.trial AND m.plant = t.plant AND m.scenario = "
               "t.scenario AND m.measurement = t.measurement AND m.sweep_point = t.sweep_point " +
               where +
               " ORDER BY t.sweep_point, t.trial, t.plant, t.scenario, t.measurement, m.estimator, "
               "m.state")
                  .c_str());
  if (!where.empty()) s.bind(1, bound);
  std::vector<vocabulary::TrialRow> list;
  while (s.step()) {
    vocabulary::TrialRow r;
    int column = 0;
    r.trial = s.integer(column++);
    r.plant = stored_name(s.text(column++), "trials.plant");
    r.scenario = stored_name(s.text(column++), "trials.scenario");
    r.measurement = stored_name(s.text(column++), "trials.measurement");
    r.sweep_point = s.integer(column++);
    r.status = s.text(column++);
    r.payload = s.real(column++);
    r.delta_a_norm = s.real(column++);
    r.uncertainty_norm = s.real(column++);
    r.covered = s.integer(column++);
    r.l2_gain = s.real(column++);
    const std::string estimator = s.text(column++);
    if (!estimator.empty()) r.estimator = estimator_named(estimator, db_->path());
    r.state = s.integer(column++);
    for (double& value : r.values) value = s.real(column++);
    r.diverged = s.integer(column++);
    r.diverged_at = s.real(column++);
    list.push_back(std::move(r));
  }
  return list;
}

std::vector<vocabulary::TrialRow> ResultReader::export_rows() const {
  return rows("", true, 0);
}

std::vector<vocabulary::TrialRow> ResultReader::metric_rows(std::int64_t end_trial) const {
  return rows("WHERE t.trial < ?", false, end_trial);
}

std::vector<vocabulary::TrialRow> ResultReader::trial_metric_rows(std::int64_t trial) const {
  return rows("WHERE t.trial = ?", false, trial);
}

std::vector<vocabulary::RepresentativeTrial> ResultReader::representative_series() const {
  // An earlier build's table holds a leading part of the columns; the rest read as NaN.
  const std::size_t width = stored_series_width(*db_);
  std::string columns;
  for (std::size_t c = 0; c < width; ++c) columns += ", " + vocabulary::series_columns()[c];
  Statement s(*db_, ("SELECT plant, scenario, measurement, sweep_point, trial" + columns +
                     " FROM series ORDER BY plant, scenario, measurement, sweep_point, k")
                        .c_str());
  std::vector<vocabulary::RepresentativeTrial> list;
  while (s.step()) {
    if (list.empty() || list.back().plant != s.text(0) || list.back().scenario != s.text(1) ||
        list.back().measurement != s.text(2) || list.back().sweep_point != s.integer(3)) {
      const vocabulary::Case where = stored_case(s);
      list.push_back(
          {where.plant, where.scenario, where.measurement, s.integer(4), {}, where.sweep_point});
    }
    vocabulary::SeriesRow row;
    row.fill(std::numeric_limits<double>::quiet_NaN());
    for (std::size_t c = 0; c < width; ++c) row[c] = s.real(static_cast<int>(5 + c));
    list.back().rows.push_back(row);
  }
  return list;
}

}  // namespace hinfmc::study
