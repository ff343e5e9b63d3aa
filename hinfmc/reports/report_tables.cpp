#include "hinfmc/reports/report_tables.hpp"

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
std::string csv_number(double value) {
  if (std::isnan(value)) return "";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace

std::vector<Case> report_cases(const ReportInput& input) {
  std::vector<vocabulary::Case> ids;
  auto add = [&](const std::string& plant, const std::string& scenario,
                 const std::string& measurement, std::int64_t point) {
    const vocabulary::Case id{plant, scenario, measurement, point};
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  };
  for (const vocabulary::Case& c : input.summary.cases())
    add(c.plant, c.scenario, c.measurement, c.sweep_point);
  for (const vocabulary::TrialRow& row : input.rows)
    add(row.plant, row.scenario, row.measurement, row.sweep_point);
  for (const vocabulary::RepresentativeTrial& r : input.representative)
    add(r.plant, r.scenario, r.measurement, r.sweep_point);

  std::vector<Case> cases;
  std::set<std::string> keys;
  for (const vocabulary::Case& id : ids) {
    const std::string base = file_safe(id.plant + "_" + id.scenario + "_" + id.measurement +
                                       (id.sweep_point == vocabulary::Case::kNoSweep
                                            ? std::string()
                                            : "_point-" + std::to_string(id.sweep_point)));
    std::string key = base;
    for (int suffix = 2; keys.count(key); ++suffix) key = base + "-" + std::to_string(suffix);
    keys.insert(key);
    cases.push_back({id.plant, id.scenario, id.measurement, key, id.sweep_point});
  }
  return cases;
}

double mean_of(const vocabulary::GroupCell* cell) {
  return cell ? cell->stats.mean : kNaN;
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

std::string compact(double value) {
  if (std::isnan(value)) return "n/a";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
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

std::string comparison_label(vocabulary::EstimatorId estimator, vocabulary::EstimatorId reference) {
  return std::string(vocabulary::info(estimator).label) + " vs " +
         vocabulary::info(reference).label;
}

std::string latex_tables(const vocabulary::CampaignSummary& summary,
                         const std::vector<Case>& cases) {
  using vocabulary::info;
  const std::vector<vocabulary::EstimatorId>& estimators = summary.campaign.estimators;
  const vocabulary::SummaryIndex index(summary);  // a sweep's many points: logarithmic look-ups
  std::ostringstream tex;
  tex << "% Generated by hinfmc from the campaign summary; requires \\usepackage{booktabs}.\n";
  for (const Case& c : cases) {
    // The caption states the trial count; cells can differ when an estimator diverged.
    std::int64_t n_min = std::numeric_limits<std::int64_t>::max(), n_max = 0;
    for (vocabulary::EstimatorId estimator : estimators)
      for (int state = 1; state <= 4; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
          if (const vocabulary::GroupCell* g = index.group(c.id(), estimator, state, m.id)) {
            n_min = std::min(n_min, g->stats.n);
            n_max = std::max(n_max, g->stats.n);
          }
    if (n_max == 0) n_min = 0;
    const std::string trials =
        n_min == n_max ? std::to_string(n_max) + " trials"
                       : std::to_string(n_min) + " to " + std::to_string(n_max) + " trials";
    std::string where = "the \\texttt{" + latex_escape(c.plant) + "} plant, scenario \\texttt{" +
                        latex_escape(c.scenario) + "}, " + latex_escape(c.measurement) +
                        " measurement";
    if (c.sweep_point != vocabulary::Case::kNoSweep &&
        static_cast<std::size_t>(c.sweep_point) < summary.sweep.points.size()) {
      const vocabulary::SweepPoint& p =
          summary.sweep.points[static_cast<std::size_t>(c.sweep_point)];
      where += ", sweep point " + std::to_string(c.sweep_point) + " (";
      for (std::size_t a = 0; a < p.values.size() && a < summary.sweep.axes.size(); ++a)
        where += std::string(a ? ", " : "") + "\\texttt{" +
                 latex_escape(summary.sweep.axes[a].key) + "} = " + compact(p.values[a]);
      where += ")";
    }
    const std::size_t width = estimators.size();

    tex << "\n\\begin{table}[htbp]\n  \\centering\n"
        << "  \\caption{Estimation errors on " << where << ": mean $\\pm$ 95\\,\\% CI over "
        << trials << ".}\n"
        << "  \\label{tab:errors-" << c.key << "}\n"
        << "  \\begin{tabular}{l" << std::string(width * vocabulary::kMetricCount, 'c')
        << "}\n    \\toprule\n   ";
    std::size_t column = 2;
    std::string rules;
    for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
      tex << " & \\multicolumn{" << width << "}{c}{" << m.latex << "}";
      rules += (rules.empty() ? "" : " ") + std::string("\\cmidrule(lr){") +
               std::to_string(column) + "-" + std::to_string(column + width - 1) + "}";
      column += width;
    }
    tex << " \\\\\n    " << rules << "\n    State";
    for (std::size_t m = 0; m < vocabulary::kMetricCount; ++m)
      for (vocabulary::EstimatorId estimator : estimators) tex << " & " << info(estimator).latex;
    tex << " \\\\\n    \\midrule\n";
    for (int state = 1; state <= 4; ++state) {
      tex << "    $x_" << state << "$";
      for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
        for (vocabulary::EstimatorId estimator : estimators) {
          const vocabulary::GroupCell* g = index.group(c.id(), estimator, state, m.id);
          tex << " & " << latex_cell(g ? g->stats.mean : kNaN, g ? g->stats.ci95 : kNaN);
        }
      tex << " \\\\\n";
    }
    tex << "    \\bottomrule\n  \\end{tabular}\n\\end{table}\n";

    for (const auto& [estimator, reference] : summary.comparisons()) {
      const std::string a = info(estimator).latex, b = info(reference).latex;
      tex << "\n\\begin{table}[htbp]\n  \\centering\n"
          << "  \\caption{Paired comparison on " << where << ": difference " << a << " $-$ " << b
          << " on the same trials (mean $\\pm$ 95\\,\\% CI), share of trials where " << a
          << " is better, two-sided Wilcoxon signed-rank $p$ (${}^{*}$: exact null "
             "distribution, otherwise normal approximation).}\n"
          << "  \\label{tab:paired-" << c.key << "-" << info(estimator).name << "-"
          << info(reference).name << "}\n"
          << "  \\begin{tabular}{llrcrr}\n    \\toprule\n"
          << "    State & Metric & $n$ & Difference & Win rate & $p$ \\\\\n    \\midrule\n";
      for (int state = 1; state <= 4; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
          const vocabulary::PairedCell* p = index.pair(c.id(), estimator, reference, state, m.id);
          const statistics::PairedComparison cmp =
              p ? p->comparison : statistics::PairedComparison{};
          tex << "    $x_" << state << "$ & " << m.latex << " & "
              << (p ? std::to_string(static_cast<long long>(cmp.n)) : std::string("n/a")) << " & "
              << latex_cell(cmp.mean_diff, cmp.ci95) << " & " << significant(cmp.win_rate) << " & "
              << latex_p(cmp.wilcoxon_p, cmp.wilcoxon_exact) << " \\\\\n";
        }
      tex << "    \\bottomrule\n  \\end{tabular}\n\\end{table}\n";
    }
  }
  return tex.str();
}

std::string csv_tables(const vocabulary::CampaignSummary& summary) {
  using vocabulary::info;
  const bool swept = summary.sweep.active();
  std::ostringstream csv;
  csv << "plant,scenario,measurement,estimator,state,metric,n,infinite,mean,ci95,std,min,p05,"
         "median,p95,max,win_rate,wilcoxon_p,wilcoxon_exact,holm_p"
      << (swept ? ",sweep_point" : "") << '\n';
  // A sweep's rows end with their point (a plain campaign's file is unchanged).
  auto point = [swept](const vocabulary::Case& where) {
    return swept ? "," + std::to_string(where.sweep_point) : std::string();
  };
  for (const vocabulary::GroupCell& g : summary.groups) {
    const statistics::Summary& st = g.stats;
    csv << csv_field(g.where.plant) << ',' << csv_field(g.where.scenario) << ','
        << csv_field(g.where.measurement) << ',' << info(g.estimator).name << ',' << g.state << ','
        << info(g.metric).name << ',' << st.n << ',' << g.infinite;
    for (double value : {st.mean, st.ci95, st.std, st.min, st.p05, st.median, st.p95, st.max})
      csv << ',' << csv_number(value);
    csv << ",,,," << point(g.where) << '\n';
  }
  for (const vocabulary::PairedCell& p : summary.paired) {
    const statistics::PairedComparison& cmp = p.comparison;
    csv << csv_field(p.where.plant) << ',' << csv_field(p.where.scenario) << ','
        << csv_field(p.where.measurement) << ',' << info(p.estimator).name << '-'
        << info(p.reference).name << ',' << p.state << ',' << info(p.metric).name << ',' << cmp.n
        << ",," << csv_number(cmp.mean_diff) << ',' << csv_number(cmp.ci95) << ",,,,,,,"
        << csv_number(cmp.win_rate) << ',' << csv_number(cmp.wilcoxon_p) << ','
        << (cmp.wilcoxon_exact ? "true" : "false") << ',' << csv_number(p.holm_p) << point(p.where)
        << '\n';
  }
  return csv.str();
}

}  // namespace hinfmc::reports::detail
