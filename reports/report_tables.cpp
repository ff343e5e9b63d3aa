#include "reports/report_tables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>

namespace hinfmc::reports::detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string file_safe(const std::string& text) {
  std::string out = text;
  for (char& c : out) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '.';
    if (!keep) c = '_';
  }
  return out;
}

std::string text_of(const OrderedJson& entry, const char* key) {
  const auto it = entry.find(key);
  return it != entry.end() && it->is_string() ? it->get<std::string>() : std::string();
}

bool same_case(const OrderedJson& entry, const Case& c) {
  return text_of(entry, "plant") == c.plant && text_of(entry, "scenario") == c.scenario;
}

bool flag(const OrderedJson* entry, const char* key) {
  if (!entry || !entry->is_object()) return false;
  const auto it = entry->find(key);
  return it != entry->end() && it->is_boolean() && it->get<bool>();
}

int state_of(const OrderedJson& entry) {
  const auto it = entry.find("state");
  return it != entry.end() && it->is_number_integer() ? it->get<int>() : 0;
}

std::string latex_escape(const std::string& text) {
  std::string out;
  for (char c : text) switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      default:
        out += c;
    }
  return out;
}

/// A number for LaTeX math mode: significant() with an exponent written as ×10^{e}.
std::string latex_number(double value) {
  const std::string text = significant(value);
  const auto e = text.find('e');
  if (e == std::string::npos) return text;
  const int exponent = std::stoi(text.substr(e + 1));
  return text.substr(0, e) + "\\times 10^{" + std::to_string(exponent) + "}";
}

/// A p-value for LaTeX: p_value_text() in math mode with the exponent as ×10^{e}, and a
/// star when it comes from the exact distribution (inside the math, since "$$" would open
/// display math).
std::string latex_p(double p, bool exact) {
  if (std::isnan(p)) return "n/a";
  std::string text = p_value_text(p);
  const auto e = text.find('e');
  if (e != std::string::npos)
    text = text.substr(0, e) + "\\times 10^{" + std::to_string(std::stoi(text.substr(e + 1))) + "}";
  return "$" + text + (exact ? "{}^{*}" : "") + "$";
}

/// mean ± ci95 of a cell for LaTeX; "n/a" (text mode) when the mean is undefined.
std::string latex_cell(double mean, double ci95) {
  if (std::isnan(mean)) return "n/a";
  if (std::isnan(ci95)) return "$" + latex_number(mean) + "$";
  return "$" + latex_number(mean) + " \\pm " + latex_number(ci95) + "$";
}

std::string latex_metric(const std::string& metric) {
  if (metric == "rmse") return "RMSE";
  if (metric == "nrmse") return "NRMSE (\\%)";
  return "$R^2$";
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

/// Full precision, so tables.csv reads back bit-exact; empty for an undefined value.
std::string csv_number(const OrderedJson& entry, const char* key) {
  const double value = number(&entry, key);
  if (std::isnan(value)) return "";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string csv_integer(const OrderedJson& entry, const char* key) {
  const auto it = entry.find(key);
  return it != entry.end() && it->is_number() ? it->dump() : std::string();
}

}  // namespace

std::vector<Case> report_cases(const ReportInput& input) {
  std::vector<std::pair<std::string, std::string>> pairs;
  auto add = [&](const std::string& plant, const std::string& scenario) {
    if (std::find(pairs.begin(), pairs.end(), std::make_pair(plant, scenario)) == pairs.end())
      pairs.emplace_back(plant, scenario);
  };
  const auto groups = input.summary.find("groups");
  if (groups != input.summary.end() && groups->is_array())
    for (const auto& g : *groups) add(text_of(g, "plant"), text_of(g, "scenario"));
  for (const MetricRow& row : input.rows) add(row.plant, row.scenario);
  for (const RepresentativeTrial& r : input.representative) add(r.plant, r.scenario);

  std::vector<Case> cases;
  std::set<std::string> keys;
  for (const auto& [plant, scenario] : pairs) {
    const std::string base = file_safe(plant + "_" + scenario);
    std::string key = base;
    for (int suffix = 2; keys.count(key); ++suffix) key = base + "-" + std::to_string(suffix);
    keys.insert(key);
    cases.push_back({plant, scenario, key});
  }
  return cases;
}

const OrderedJson* find_group(const OrderedJson& summary, const Case& c,
                              const std::string& estimator, int state, const std::string& metric) {
  const auto groups = summary.find("groups");
  if (groups == summary.end() || !groups->is_array()) return nullptr;
  for (const auto& g : *groups)
    if (same_case(g, c) && text_of(g, "estimator") == estimator && state_of(g) == state &&
        text_of(g, "metric") == metric)
      return &g;
  return nullptr;
}

const OrderedJson* find_paired(const OrderedJson& summary, const Case& c, int state,
                               const std::string& metric) {
  const auto paired = summary.find("paired");
  if (paired == summary.end() || !paired->is_array()) return nullptr;
  for (const auto& p : *paired)
    if (same_case(p, c) && state_of(p) == state && text_of(p, "metric") == metric) return &p;
  return nullptr;
}

double number(const OrderedJson* entry, const char* key) {
  if (!entry || !entry->is_object()) return kNaN;
  const auto it = entry->find(key);
  return it != entry->end() && it->is_number() ? it->get<double>() : kNaN;
}

std::string significant(double value, int digits) {
  if (std::isnan(value)) return "n/a";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%#.*g", digits, value);
  std::string text = buffer;
  // "%#g" keeps a trailing point on integers ("12."), which reads as a typo in a table.
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text;
}

std::string p_value_text(double p) {
  if (std::isnan(p)) return "n/a";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2g", p);
  return buffer;
}

std::string json_text(const OrderedJson& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

std::string metric_label(const std::string& metric) {
  if (metric == "rmse") return "RMSE";
  if (metric == "nrmse") return "NRMSE (%)";
  if (metric == "r2") return "R²";
  return metric;
}

std::string estimator_label(const std::string& estimator) {
  if (estimator == "hinf") return "H∞";
  if (estimator == "ekf") return "EKF";
  return estimator;
}

std::string latex_tables(const OrderedJson& summary, const std::vector<Case>& cases) {
  std::ostringstream tex;
  tex << "% Generated by hinfmc from the campaign summary; requires \\usepackage{booktabs}.\n";
  for (const Case& c : cases) {
    // The caption states the trial count; cells can differ when an estimator diverged.
    std::int64_t n_min = std::numeric_limits<std::int64_t>::max(), n_max = 0;
    for (const char* estimator : kEstimators)
      for (int state = 1; state <= 4; ++state)
        for (const char* metric : kMetrics)
          if (const double count = number(find_group(summary, c, estimator, state, metric), "n");
              !std::isnan(count)) {
            const auto n = static_cast<std::int64_t>(count);
            n_min = std::min(n_min, n);
            n_max = std::max(n_max, n);
          }
    if (n_max == 0) n_min = 0;
    const std::string trials =
        n_min == n_max ? std::to_string(n_max) + " trials"
                       : std::to_string(n_min) + " to " + std::to_string(n_max) + " trials";
    const std::string where = "the \\texttt{" + latex_escape(c.plant) +
                              "} plant, scenario \\texttt{" + latex_escape(c.scenario) + "}";

    tex << "\n\\begin{table}[htbp]\n  \\centering\n"
        << "  \\caption{Estimation errors on " << where << ": mean $\\pm$ 95\\,\\% CI over "
        << trials << ".}\n"
        << "  \\label{tab:errors-" << c.key << "}\n"
        << "  \\begin{tabular}{lcccccc}\n    \\toprule\n"
        << "    & \\multicolumn{2}{c}{RMSE} & \\multicolumn{2}{c}{NRMSE (\\%)} & "
           "\\multicolumn{2}{c}{$R^2$} \\\\\n"
        << "    \\cmidrule(lr){2-3} \\cmidrule(lr){4-5} \\cmidrule(lr){6-7}\n"
        << "    State & $H_\\infty$ & EKF & $H_\\infty$ & EKF & $H_\\infty$ & EKF \\\\\n"
        << "    \\midrule\n";
    for (int state = 1; state <= 4; ++state) {
      tex << "    $x_" << state << "$";
      for (const char* metric : kMetrics)
        for (const char* estimator : kEstimators) {
          const OrderedJson* g = find_group(summary, c, estimator, state, metric);
          tex << " & " << latex_cell(number(g, "mean"), number(g, "ci95"));
        }
      tex << " \\\\\n";
    }
    tex << "    \\bottomrule\n  \\end{tabular}\n\\end{table}\n";

    tex << "\n\\begin{table}[htbp]\n  \\centering\n"
        << "  \\caption{Paired comparison on " << where
        << ": difference $H_\\infty - \\mathrm{EKF}$ on the same trials (mean $\\pm$ 95\\,\\% "
           "CI), share of trials where $H_\\infty$ is better, two-sided Wilcoxon signed-rank "
           "$p$ (${}^{*}$: exact null distribution, otherwise normal approximation).}\n"
        << "  \\label{tab:paired-" << c.key << "}\n"
        << "  \\begin{tabular}{llrcrr}\n    \\toprule\n"
        << "    State & Metric & $n$ & Difference & Win rate & $p$ \\\\\n    \\midrule\n";
    for (int state = 1; state <= 4; ++state)
      for (const char* metric : kMetrics) {
        const OrderedJson* p = find_paired(summary, c, state, metric);
        const double n = number(p, "n");
        const bool exact = flag(p, "wilcoxon_exact");
        tex << "    $x_" << state << "$ & " << latex_metric(metric) << " & "
            << (std::isnan(n) ? std::string("n/a") : std::to_string(static_cast<long long>(n)))
            << " & " << latex_cell(number(p, "mean_diff"), number(p, "ci95")) << " & "
            << significant(number(p, "win_rate")) << " & "
            << latex_p(number(p, "wilcoxon_p"), exact) << " \\\\\n";
      }
    tex << "    \\bottomrule\n  \\end{tabular}\n\\end{table}\n";
  }
  return tex.str();
}

std::string csv_tables(const OrderedJson& summary) {
  std::ostringstream csv;
  csv << "plant,scenario,estimator,state,metric,n,mean,ci95,std,min,p05,median,p95,max,win_rate,"
         "wilcoxon_p,wilcoxon_exact\n";
  const auto groups = summary.find("groups");
  if (groups != summary.end() && groups->is_array())
    for (const auto& g : *groups) {
      csv << csv_field(text_of(g, "plant")) << ',' << csv_field(text_of(g, "scenario")) << ','
          << csv_field(text_of(g, "estimator")) << ',' << state_of(g) << ','
          << csv_field(text_of(g, "metric")) << ',' << csv_integer(g, "n");
      for (const char* key : {"mean", "ci95", "std", "min", "p05", "median", "p95", "max"})
        csv << ',' << csv_number(g, key);
      csv << ",,,\n";
    }
  const auto paired = summary.find("paired");
  if (paired != summary.end() && paired->is_array())
    for (const auto& p : *paired) {
      csv << csv_field(text_of(p, "plant")) << ',' << csv_field(text_of(p, "scenario"))
          << ",hinf-ekf," << state_of(p) << ',' << csv_field(text_of(p, "metric")) << ','
          << csv_integer(p, "n") << ',' << csv_number(p, "mean_diff") << ','
          << csv_number(p, "ci95") << ",,,,,,," << csv_number(p, "win_rate") << ','
          << csv_number(p, "wilcoxon_p") << ',' << (flag(&p, "wilcoxon_exact") ? "true" : "false")
          << '\n';
    }
  return csv.str();
}

}  // namespace hinfmc::reports::detail
