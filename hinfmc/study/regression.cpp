#include "hinfmc/study/regression.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/store/summarize.hpp"
#include "hinfmc/vocabulary/trial_rows.hpp"

namespace hinfmc::study {

namespace {

using OrderedJson = vocabulary::OrderedJson;

/// A baseline row: trial, plant, scenario, measurement, status, estimator, state, payload,
/// delta_a_norm, uncertainty_norm, every metric of the vocabulary, diverged (row_columns()
/// names them).
constexpr std::size_t kStatus = 4, kEstimator = 5, kState = 6;
constexpr std::size_t kFirstValue = 7;  ///< payload; the values run to the last metric
constexpr std::size_t kValues = 3 + vocabulary::kMetricCount;
constexpr std::size_t kDiverged = kFirstValue + kValues;
constexpr std::size_t kRowWidth = kDiverged + 1;  ///< row_columns().size()

OrderedJson row_columns(bool swept) {
  OrderedJson columns = {"trial",     "plant", "scenario", "measurement",  "status",
                         "estimator", "state", "payload",  "delta_a_norm", "uncertainty_norm"};
  for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) columns.push_back(m.name);
  columns.push_back(vocabulary::kDivergedColumn);
  if (swept) columns.push_back("sweep_point");  // a sweep campaign's rows end with their point
  return columns;
}

OrderedJson row_json(const vocabulary::TrialRow& r) {
  OrderedJson row = {r.trial,
                     r.plant,
                     r.scenario,
                     r.measurement,
                     r.status,
                     r.estimator ? vocabulary::info(*r.estimator).name : "",
                     r.state,
                     json_number(r.payload),
                     json_number(r.delta_a_norm),
                     json_number(r.uncertainty_norm)};
  for (double v : r.values) row.push_back(json_number(v));
  row.push_back(r.diverged);
  if (r.sweep_point >= 0) row.push_back(r.sweep_point);
  return row;
}

}  // namespace

OrderedJson build_baseline(const std::string& dir) {
  const ResultReader results = ResultReader::open_directory(dir);
  const CampaignRecord c = results.campaign();
  OrderedJson rows = OrderedJson::array();
  bool swept = false;
  for (const vocabulary::TrialRow& r : results.export_rows()) {
    rows.push_back(row_json(r));
    swept = swept || r.sweep_point >= 0;
  }
  const OrderedJson summary = vocabulary::to_json(summarize_campaign(results));
  return {{"format", kBaselineFormat},
          {"campaign", {{"name", c.name}, {"seed", c.seed}, {"trials", c.trials}}},
          {"config", OrderedJson::parse(c.config_json)},
          {"row_columns", row_columns(swept)},
          {"rows", rows},
          {"summary", {{"groups", summary["groups"]}, {"paired", summary["paired"]}}}};
}

namespace {

/// Collects drift messages.
class DriftReport {
 public:
  DriftReport(double rtol, double atol) : rtol_(rtol), atol_(atol) {}
  void compare(const std::string& where, const OrderedJson& now, const OrderedJson& then) {
    if (then.is_null() || now.is_null()) {
      if (then.is_null() != now.is_null())
        add(where + ": " + text(then) + " -> " + text(now) + " (defined/undefined changed)");
      return;
    }
    if (then.is_number() && now.is_number()) {
      const double a = now.get<double>(), b = then.get<double>();
      const double delta = std::abs(a - b);
      if (delta > atol_ + rtol_ * std::abs(b)) {
        std::ostringstream message;
        message.precision(17);
        message << where << ": " << b << " -> " << a << " (moved by " << std::showpos << a - b
                << std::noshowpos;
        if (b != 0) message << ", relative " << delta / std::abs(b);
        message << ")";
        add(message.str());
      }
      return;
    }
    if (now != then) add(where + ": " + text(then) + " -> " + text(now));
  }
  void add(const std::string& message) { messages_.push_back(message); }
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  static std::string text(const OrderedJson& j) { return j.is_null() ? "undefined" : j.dump(); }
  double rtol_, atol_;
  std::vector<std::string> messages_;
};

/// A baseline that is JSON of the right format but not of the right shape: its message says
/// what is wrong; compare_with_baseline() adds the file.
struct MalformedBaseline : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Names a row; nlohmann::json::exception or MalformedBaseline when it is not a row of
/// row_columns().
std::string row_key(const OrderedJson& row) {
  if (!row.is_array() || (row.size() != kRowWidth && row.size() != kRowWidth + 1))
    throw MalformedBaseline("a row of " + std::to_string(kRowWidth) + " values (" +
                            std::to_string(kRowWidth + 1) + " in a sweep) was expected, got " +
                            row.dump().substr(0, 80));
  return "trial " + row.at(0).dump() + " " + row.at(1).get<std::string>() + "/" +
         row.at(2).get<std::string>() + "/" + row.at(3).get<std::string>() +
         (row.size() > kRowWidth ? "/point-" + row.at(kRowWidth).dump() : "") +
         (row.at(kEstimator).get<std::string>().empty()
              ? ""
              : " " + row.at(kEstimator).get<std::string>() + " x" + row.at(kState).dump());
}

/// A cell's field, null when absent (a baseline may lack a field this version writes).
OrderedJson field_of(const OrderedJson& cell, const char* field) {
  return cell.is_object() && cell.contains(field) ? cell.at(field) : OrderedJson();
}

/// Names a summary cell. Baselines written before comparisons named their estimators hold
/// only the comparison of the first two estimators, hinf against ekf.
std::string group_key(const OrderedJson& g, bool paired) {
  std::string key = g.at("plant").get<std::string>() + "/" + g.at("scenario").get<std::string>() +
                    "/" + g.value("measurement", std::string("full"));
  if (g.contains("sweep_point")) key += "/point-" + g.at("sweep_point").dump();
  if (paired)
    key += " " +
           g.value("estimator", std::string(vocabulary::info(vocabulary::EstimatorId::Hinf).name)) +
           "-" +
           g.value("reference", std::string(vocabulary::info(vocabulary::EstimatorId::Ekf).name));
  else
    key += " " + g.at("estimator").get<std::string>();
  return key + " x" + g.at("state").dump() + " " + g.at("metric").get<std::string>();
}

void compare_lists(DriftReport& report, const OrderedJson& now, const OrderedJson& then,
                   const std::string& what, const std::vector<const char*>& fields) {
  const bool paired = what == "paired";
  std::map<std::string, const OrderedJson*> index;
  for (const auto& g : then)
    if (!index.emplace(group_key(g, paired), &g).second)
      throw MalformedBaseline(what + " " + group_key(g, paired) + " appears twice");
  for (const auto& g : now) {
    const std::string key = group_key(g, paired);
    const auto found = index.find(key);
    if (found == index.end()) {
      report.add(what + " " + key + ": not in the baseline");
      continue;
    }
    for (const char* field : fields)
      report.compare(what + " " + key + " " + field, field_of(g, field),
                     field_of(*found->second, field));
    index.erase(found);
  }
  for (const auto& [key, g] : index) report.add(what + " " + key + ": missing from this run");
}

/// compare_with_baseline() on a baseline whose shape it checks as it reads.
std::vector<std::string> compare_checked(const OrderedJson& now, const OrderedJson& then,
                                         const Tolerance& tolerance) {
  DriftReport report(tolerance.rtol, tolerance.atol);
  const std::string difference = config_difference(comparable_config(then.at("config")),
                                                   now.at("config"), "baseline", "this campaign");
  if (!difference.empty())
    report.add("configuration: differs from the baseline's (the campaign is not the same): " +
               difference);
  std::map<std::string, const OrderedJson*> rows;
  // A duplicated row would be compared once and its copy dropped unseen: it is refused.
  for (const auto& row : then.at("rows"))
    if (!rows.emplace(row_key(row), &row).second)
      throw MalformedBaseline("row " + row_key(row) + " appears twice");
  const OrderedJson columns = row_columns(false);  // the named columns (a point comes last)
  for (const auto& row : now["rows"]) {
    const std::string key = row_key(row);
    const auto found = rows.find(key);
    if (found == rows.end()) {
      report.add(key + ": not in the baseline");
      continue;
    }
    const OrderedJson& old = *found->second;
    report.compare(key + " status", row.at(kStatus), old.at(kStatus));
    for (std::size_t i = kFirstValue; i < kFirstValue + kValues; ++i)
      report.compare(key + " " + columns[i].get<std::string>(), row.at(i), old.at(i));
    report.compare(key + " " + columns[kDiverged].get<std::string>(), row.at(kDiverged),
                   old.at(kDiverged));
    rows.erase(found);
  }
  for (const auto& [key, row] : rows) report.add(key + ": missing from this run");
  compare_lists(report, now["summary"]["groups"], then.at("summary").at("groups"), "summary",
                {"n", "mean", "std", "ci95", "min", "p05", "median", "p95", "max"});
  compare_lists(report, now["summary"]["paired"], then.at("summary").at("paired"), "paired",
                {"n", "mean_diff", "ci95", "win_rate", "wilcoxon_p"});
  return report.messages();
}

}  // namespace

OrderedJson read_baseline(const std::string& path) {
  return parse_baseline(read_text_file(path, "baseline file", kMaxBaselineBytes), path);
}

OrderedJson parse_baseline(const std::string& text, const std::string& path) {
  OrderedJson then;
  try {
    then = OrderedJson::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not a JSON baseline (" + std::string(e.what()) + ")");
  }
  // The format is checked before anything is read as a string: "format": 2 is bad input.
  const OrderedJson format =
      then.is_object() && then.contains("format") ? then["format"] : OrderedJson();
  if (!format.is_string() || format.get<std::string>() != kBaselineFormat)
    throw InputError(path + ": not an hinfmc baseline (expected \"format\": \"" + kBaselineFormat +
                     "\", got " +
                     (then.is_object() && then.contains("format") ? format.dump().substr(0, 80)
                                                                  : std::string("none")) +
                     ")");
  if (!then.contains("rows") || !then["rows"].is_array() || !then.contains("summary") ||
      !then["summary"].is_object() || !then["summary"].contains("groups") ||
      !then["summary"]["groups"].is_array() || !then["summary"].contains("paired") ||
      !then["summary"]["paired"].is_array() || !then.contains("config"))
    throw InputError(path +
                     ": malformed baseline (expected rows[], summary.groups[], summary.paired[] "
                     "and config)");
  return then;
}

std::vector<std::string> compare_with_baseline(const OrderedJson& now, const OrderedJson& then,
                                               const Tolerance& tolerance,
                                               const std::string& baseline_name) {
  // Every read of the baseline is checked (at(), row_key()): a malformed one is bad input.
  try {
    return compare_checked(now, then, tolerance);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(baseline_name + ": malformed baseline (" + std::string(e.what()) + ")");
  } catch (const MalformedBaseline& e) {
    throw InputError(baseline_name + ": malformed baseline (" + std::string(e.what()) + ")");
  }
}

}  // namespace hinfmc::study
