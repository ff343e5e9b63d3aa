#include "study/campaign_summary.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

#include "study/output.hpp"
#include "study/statistics.hpp"

namespace hinfmc::study {

namespace {

const char* const kMetrics[3] = {"rmse", "nrmse", "r2"};

struct Group {
  std::string plant, scenario;
};

std::vector<Group> stored_groups(Database& db) {
  Statement s(db, "SELECT DISTINCT plant, scenario FROM trials ORDER BY plant, scenario");
  std::vector<Group> groups;
  while (s.step()) groups.push_back({s.text(0), s.text(1)});
  return groups;
}

std::vector<double> column(Database& db, const std::string& metric, const Group& g,
                           const std::string& estimator, int state) {
  Statement s(db, ("SELECT " + metric +
                   " FROM metrics WHERE plant = ? AND scenario = ? AND estimator = ? AND "
                   "state = ? AND " +
                   metric + " IS NOT NULL ORDER BY trial")
                      .c_str());
  s.bind(1, g.plant);
  s.bind(2, g.scenario);
  s.bind(3, estimator);
  s.bind(4, static_cast<std::int64_t>(state));
  std::vector<double> values;
  while (s.step()) values.push_back(s.real(0));
  return values;
}

/// H∞ and EKF values of one metric on the same trials (NaN where one is undefined).
std::pair<std::vector<double>, std::vector<double>> pairs(Database& db, const std::string& metric,
                                                          const Group& g, int state) {
  Statement s(db, ("SELECT h." + metric + ", e." + metric +
                   " FROM metrics h JOIN metrics e ON h.trial = e.trial AND h.plant = e.plant "
                   "AND h.scenario = e.scenario AND h.state = e.state WHERE h.estimator = 'hinf' "
                   "AND e.estimator = 'ekf' AND h.plant = ? AND h.scenario = ? AND h.state = ? "
                   "ORDER BY h.trial")
                      .c_str());
  s.bind(1, g.plant);
  s.bind(2, g.scenario);
  s.bind(3, static_cast<std::int64_t>(state));
  std::pair<std::vector<double>, std::vector<double>> result;
  while (s.step()) {
    result.first.push_back(s.real(0));
    result.second.push_back(s.real(1));
  }
  return result;
}

std::int64_t count(Database& db, const std::string& sql) {
  Statement s(db, sql.c_str());
  return s.step() ? s.integer(0) : 0;
}

}  // namespace

OrderedJson summarize_campaign(Database& db) {
  const CampaignRecord c = read_campaign(db);
  OrderedJson summary;
  summary["campaign"] = {
      {"name", c.name},
      {"seed", c.seed},
      {"trials", c.trials},
      {"shard", std::to_string(c.shard_index) + "/" + std::to_string(c.shard_count)},
      {"trial_range", {c.first_trial, c.end_trial}},
      {"trials_stored", count(db, "SELECT COUNT(DISTINCT trial) FROM trials")},
      {"version", c.version},
      {"started_at", c.started_at},
      {"finished_at", c.finished_at.empty() ? OrderedJson(nullptr) : OrderedJson(c.finished_at)},
      {"config_source", c.config_source},
      {"config", OrderedJson::parse(c.config_json)}};
  OrderedJson design = OrderedJson::array();
  if (!c.design_json.empty())
    for (const auto& d : OrderedJson::parse(c.design_json))
      design.push_back({{"phi_gain", d.value("phi_gain", 0.0)},
                        {"formulation", d.value("formulation", "")},
                        {"gamma", d.contains("gamma") ? d["gamma"] : OrderedJson(nullptr)},
                        {"certified", d.value("certified", false)}});
  summary["design"] = design;

  OrderedJson groups = OrderedJson::array(), paired = OrderedJson::array();
  for (const Group& g : stored_groups(db)) {
    for (const char* estimator : {"hinf", "ekf"})
      for (int state = 1; state <= 4; ++state)
        for (const char* metric : kMetrics) {
          const Summary s = summarize(column(db, metric, g, estimator, state));
          groups.push_back({{"plant", g.plant},
                            {"scenario", g.scenario},
                            {"estimator", estimator},
                            {"state", state},
                            {"metric", metric},
                            {"n", s.n},
                            {"mean", json_number(s.mean)},
                            {"std", json_number(s.std)},
                            {"ci95", json_number(s.ci95)},
                            {"min", json_number(s.min)},
                            {"p05", json_number(s.p05)},
                            {"median", json_number(s.median)},
                            {"p95", json_number(s.p95)},
                            {"max", json_number(s.max)}});
        }
    for (int state = 1; state <= 4; ++state)
      for (const char* metric : kMetrics) {
        const auto [hinf, ekf] = pairs(db, metric, g, state);
        const PairedComparison p =
            compare_paired(hinf, ekf, std::string(metric) == "r2" ? Better::Higher : Better::Lower);
        paired.push_back({{"plant", g.plant},
                          {"scenario", g.scenario},
                          {"state", state},
                          {"metric", metric},
                          {"n", p.n},
                          {"mean_diff", json_number(p.mean_diff)},
                          {"ci95", json_number(p.ci95)},
                          {"win_rate", json_number(p.win_rate)},
                          {"wilcoxon_p", json_number(p.wilcoxon_p)},
                          {"wilcoxon_exact", p.wilcoxon_exact}});
      }
  }
  summary["groups"] = groups;
  summary["paired"] = paired;

  OrderedJson failures;
  failures["failed_trials"] = count(db, "SELECT COUNT(*) FROM trials WHERE status = 'failed'");
  OrderedJson reasons = OrderedJson::array();
  {
    Statement s(db,
                "SELECT plant, scenario, reason, COUNT(*), MIN(trial) FROM trials WHERE status = "
                "'failed' GROUP BY plant, scenario, reason ORDER BY plant, scenario, reason");
    while (s.step())
      reasons.push_back({{"plant", s.text(0)},
                         {"scenario", s.text(1)},
                         {"reason", s.text(2)},
                         {"count", s.integer(3)},
                         {"first_trial", s.integer(4)}});
  }
  failures["reasons"] = reasons;
  OrderedJson diverged = OrderedJson::array();
  {
    Statement s(db,
                "SELECT t.plant, t.scenario, e.estimator, COALESCE(d.n, 0) FROM (SELECT DISTINCT "
                "plant, scenario FROM trials) t CROSS JOIN (SELECT 'hinf' AS estimator UNION ALL "
                "SELECT 'ekf') e LEFT JOIN (SELECT plant, scenario, estimator, COUNT(DISTINCT "
                "trial) AS n FROM metrics WHERE diverged = 1 GROUP BY plant, scenario, estimator) "
                "d ON d.plant = t.plant AND d.scenario = t.scenario AND d.estimator = "
                "e.estimator ORDER BY t.plant, t.scenario, e.estimator DESC");
    while (s.step())
      diverged.push_back({{"plant", s.text(0)},
                          {"scenario", s.text(1)},
                          {"estimator", s.text(2)},
                          {"diverged_trials", s.integer(3)}});
  }
  failures["diverged"] = diverged;
  summary["failures"] = failures;
  return summary;
}

std::string format_tables(const OrderedJson& summary) {
  std::ostringstream out;
  auto find = [&](const OrderedJson& list, const std::string& plant, const std::string& scenario,
                  const std::string& estimator, int state, const std::string& metric) {
    for (const auto& g : list)
      if (g["plant"] == plant && g["scenario"] == scenario && g["state"] == state &&
          g["metric"] == metric && (estimator.empty() || g["estimator"] == estimator))
        return g;
    return OrderedJson();
  };
  auto cell = [](const OrderedJson& g, int precision) {
    std::ostringstream c;
    if (g.is_null() || g["mean"].is_null()) return std::string("        n/a      ");
    c << std::fixed << std::setprecision(precision) << g["mean"].get<double>() << " ±"
      << (g["ci95"].is_null() ? 0.0 : g["ci95"].get<double>());
    std::string text = c.str();
    return std::string(text.size() < 17 ? 17 - text.size() : 0, ' ') + text;
  };
  std::vector<std::pair<std::string, std::string>> seen;
  for (const auto& g : summary["groups"]) {
    const std::pair<std::string, std::string> key{g["plant"], g["scenario"]};
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(key);
    const std::int64_t n = find(summary["groups"], key.first, key.second, "hinf", 1, "rmse")["n"];
    out << "\n"
        << key.second << " on the " << key.first << " plant (mean ± 95 % CI over " << n
        << " trials; win = share of trials where H∞ beats the EKF; p = Wilcoxon)\n"
        << "State |           RMSE H∞               EKF |        NRMSE % H∞               EKF |"
           "              R² H∞               EKF | RMSE win      p\n";
    for (int state = 1; state <= 4; ++state) {
      out << "x" << state << "    |";
      for (const char* metric : kMetrics) {
        const int precision = std::string(metric) == "nrmse" ? 2 : 4;
        out << ' '
            << cell(find(summary["groups"], key.first, key.second, "hinf", state, metric),
                    precision)
            << ' '
            << cell(find(summary["groups"], key.first, key.second, "ekf", state, metric), precision)
            << " |";
      }
      const OrderedJson p = find(summary["paired"], key.first, key.second, "", state, "rmse");
      std::ostringstream tail;
      tail << std::fixed << std::setprecision(2)
           << (p["win_rate"].is_null() ? NAN : p["win_rate"].get<double>()) << std::scientific
           << std::setprecision(1) << "  "
           << (p["wilcoxon_p"].is_null() ? NAN : p["wilcoxon_p"].get<double>());
      out << "  " << tail.str() << "\n";
    }
  }
  const auto& failures = summary["failures"];
  out << "\nfailed trials: " << failures["failed_trials"].get<std::int64_t>() << "; diverged:";
  for (const auto& d : failures["diverged"])
    out << " " << d["plant"].get<std::string>() << "/" << d["scenario"].get<std::string>() << "/"
        << d["estimator"].get<std::string>() << " " << d["diverged_trials"].get<std::int64_t>();
  out << "\n";
  return out.str();
}

OrderedJson write_summary(const std::string& dir) {
  auto db = open_results_read_only(results_database_path(dir));
  OrderedJson summary = summarize_campaign(*db);
  write_file_atomically(dir + "/summary.json", summary.dump(2) + "\n", "--out");
  return summary;
}

}  // namespace hinfmc::study
