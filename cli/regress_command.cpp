// hinfmc regress: compare a campaign's per-trial metrics and summary with a stored baseline.
//
// Baseline file (JSON, "format": "hinfmc-baseline-1"): the campaign's name, seed, trial
// count and configuration, every export row (trial, plant, scenario, status, estimator,
// state, payload, delta_a_norm, every metric of the vocabulary, diverged) and the summary's
// groups[] and paired[]. A value drifts when |now − baseline| > atol + rtol·|baseline|; undefined
// values (NaN / null) must stay undefined. Missing or extra rows are drift too.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "cli/argument_parsing.hpp"
#include "cli/commands.hpp"
#include "study/campaign_summary.hpp"
#include "study/errors.hpp"
#include "study/output.hpp"
#include "study/result_reader.hpp"
#include "vocabulary/trial_rows.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "hinfmc-baseline-1";

struct RegressOptions {
  std::string dir;
  std::string baseline;
  std::string write_baseline;
  std::string rtol_text, atol_text;
};

using OrderedJson = vocabulary::OrderedJson;

/// A baseline row: trial, plant, scenario, status, estimator, state, payload, delta_a_norm,
/// every metric of the vocabulary, diverged (row_columns() names them).
constexpr std::size_t kFirstValue = 6;  ///< payload; the values run to the last metric
constexpr std::size_t kValues = 2 + vocabulary::kMetricCount;
constexpr std::size_t kDiverged = kFirstValue + kValues;

OrderedJson row_columns() {
  OrderedJson columns = {"trial",     "plant", "scenario", "status",
                         "estimator", "state", "payload",  "delta_a_norm"};
  for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) columns.push_back(m.name);
  columns.push_back(vocabulary::kDivergedColumn);
  return columns;
}

OrderedJson row_json(const vocabulary::TrialRow& r) {
  OrderedJson row = {r.trial,
                     r.plant,
                     r.scenario,
                     r.status,
                     r.estimator ? vocabulary::info(*r.estimator).name : "",
                     r.state,
                     json_number(r.payload),
                     json_number(r.delta_a_norm)};
  for (double v : r.values) row.push_back(json_number(v));
  row.push_back(r.diverged);
  return row;
}

OrderedJson build_baseline(const std::string& dir) {
  const ResultReader results = ResultReader::open_directory(dir);
  const CampaignRecord c = results.campaign();
  OrderedJson rows = OrderedJson::array();
  for (const vocabulary::TrialRow& r : results.export_rows()) rows.push_back(row_json(r));
  const OrderedJson summary = vocabulary::to_json(summarize_campaign(results));
  return {{"format", kFormat},
          {"campaign", {{"name", c.name}, {"seed", c.seed}, {"trials", c.trials}}},
          {"config", OrderedJson::parse(c.config_json)},
          {"row_columns", row_columns()},
          {"rows", rows},
          {"summary", {{"groups", summary["groups"]}, {"paired", summary["paired"]}}}};
}

/// Collects drift messages; prints the first ones.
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

std::string row_key(const OrderedJson& row) {
  return "trial " + row[0].dump() + " " + row[1].get<std::string>() + "/" +
         row[2].get<std::string>() +
         (row[4].get<std::string>().empty()
              ? ""
              : " " + row[4].get<std::string>() + " x" + row[5].dump());
}

/// Names a summary cell. Baselines written before comparisons named their estimators hold
/// only the comparison of the first two estimators, hinf against ekf.
std::string group_key(const OrderedJson& g, bool paired) {
  std::string key = g.at("plant").get<std::string>() + "/" + g.at("scenario").get<std::string>();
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
  for (const auto& g : then) index[group_key(g, paired)] = &g;
  for (const auto& g : now) {
    const std::string key = group_key(g, paired);
    const auto found = index.find(key);
    if (found == index.end()) {
      report.add(what + " " + key + ": not in the baseline");
      continue;
    }
    for (const char* field : fields)
      report.compare(what + " " + key + " " + field, g[field], (*found->second)[field]);
    index.erase(found);
  }
  for (const auto& [key, g] : index) report.add(what + " " + key + ": missing from this run");
}

void run_regress(const RegressOptions& o) {
  if (!o.write_baseline.empty()) {
    if (!o.baseline.empty())
      throw InputError("--write-baseline and --baseline: expected one of them, not both");
    require_writable_file(o.write_baseline, "--write-baseline");
    const OrderedJson baseline = build_baseline(o.dir);
    write_file_atomically(o.write_baseline, baseline.dump(1) + "\n", "--write-baseline");
    std::cout << "wrote baseline " << o.write_baseline << " (" << baseline["rows"].size()
              << " rows)\n";
    return;
  }
  if (o.baseline.empty())
    throw InputError("regress: expected --baseline FILE or --write-baseline FILE");
  const double rtol = o.rtol_text.empty() ? 1e-9 : parse_real(o.rtol_text, "--rtol", 0.0);
  const double atol = o.atol_text.empty() ? 1e-12 : parse_real(o.atol_text, "--atol", 0.0);
  OrderedJson then;
  try {
    then = OrderedJson::parse(read_text_file(o.baseline, "baseline file"));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(o.baseline + ": not a JSON baseline (" + std::string(e.what()) + ")");
  }
  if (!then.is_object() || then.value("format", "") != kFormat || !then["rows"].is_array() ||
      !then.contains("summary"))
    throw InputError(o.baseline + ": not an hinfmc baseline (expected \"format\": \"" + kFormat +
                     "\")");
  const OrderedJson now = build_baseline(o.dir);

  DriftReport report(rtol, atol);
  if (now["config"] != then["config"])
    report.add("configuration: differs from the baseline's (the campaign is not the same)");
  std::map<std::string, const OrderedJson*> rows;
  try {
    for (const auto& row : then["rows"]) rows[row_key(row)] = &row;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(o.baseline + ": malformed rows (" + std::string(e.what()) + ")");
  }
  for (const auto& row : now["rows"]) {
    const std::string key = row_key(row);
    const auto found = rows.find(key);
    if (found == rows.end()) {
      report.add(key + ": not in the baseline");
      continue;
    }
    const OrderedJson& old = *found->second;
    const OrderedJson columns = row_columns();
    report.compare(key + " status", row[3], old[3]);
    for (std::size_t i = kFirstValue; i < kFirstValue + kValues; ++i)
      report.compare(key + " " + columns[i].get<std::string>(), row[i], old[i]);
    report.compare(key + " " + columns[kDiverged].get<std::string>(), row[kDiverged],
                   old[kDiverged]);
    rows.erase(found);
  }
  for (const auto& [key, row] : rows) report.add(key + ": missing from this run");
  compare_lists(report, now["summary"]["groups"], then["summary"]["groups"], "summary",
                {"n", "mean", "std", "ci95", "min", "p05", "median", "p95", "max"});
  compare_lists(report, now["summary"]["paired"], then["summary"]["paired"], "paired",
                {"n", "mean_diff", "ci95", "win_rate", "wilcoxon_p"});

  const auto& drift = report.messages();
  if (drift.empty()) {
    std::cout << "regress: " << now["rows"].size() << " rows and the summary match " << o.baseline
              << " (rtol " << rtol << ", atol " << atol << ")\n";
    return;
  }
  std::cout << "regress: " << drift.size() << " value(s) drifted from " << o.baseline << " (rtol "
            << rtol << ", atol " << atol << "):\n";
  const std::size_t shown = std::min<std::size_t>(drift.size(), 50);
  for (std::size_t i = 0; i < shown; ++i) std::cout << "  " << drift[i] << '\n';
  if (shown < drift.size()) std::cout << "  ... and " << drift.size() - shown << " more\n";
  throw RegressionDrift(std::to_string(drift.size()) + " value(s) drifted, first: " + drift[0]);
}

}  // namespace

void add_regress(CLI::App& app) {
  auto o = std::make_shared<RegressOptions>();
  CLI::App* sub = app.add_subcommand(
      "regress", "Compare a campaign with a stored baseline (exit 1 on drift), or record one");
  sub->add_option("dir", o->dir, "Campaign directory")->required();
  sub->add_option("--baseline", o->baseline, "Baseline file to compare with");
  sub->add_option("--write-baseline", o->write_baseline, "Record the campaign as a baseline file");
  sub->add_option("--rtol", o->rtol_text, "Relative tolerance (default 1e-9)");
  sub->add_option("--atol", o->atol_text, "Absolute tolerance (default 1e-12)");
  sub->callback([o] { run_regress(*o); });
}

}  // namespace hinfmc::cli
