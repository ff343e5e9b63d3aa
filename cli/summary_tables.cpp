#include "cli/summary_tables.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "reports/findings.hpp"

namespace hinfmc::cli {

namespace {

using vocabulary::info;

/// "  0.0123 ±0.0004" right-aligned in `width` columns; "n/a" when undefined.
std::string cell(const vocabulary::GroupCell* g, int precision, std::size_t width) {
  std::string text = "n/a";
  if (g && !std::isnan(g->stats.mean)) {
    std::ostringstream c;
    c << std::fixed << std::setprecision(precision) << g->stats.mean << " ±"
      << (std::isnan(g->stats.ci95) ? 0.0 : g->stats.ci95);
    text = c.str();
  }
  return std::string(text.size() < width ? width - text.size() : 0, ' ') + text;
}

}  // namespace

std::string format_tables(const vocabulary::CampaignSummary& summary) {
  constexpr std::size_t kWidth = 17;
  const auto& estimators = summary.campaign.estimators;
  const auto comparisons = summary.comparisons();
  const vocabulary::MetricInfo& headline = info(vocabulary::kHeadlineMetric);
  std::ostringstream out;
  // The findings first (the same rule as the report's), then the error tables.
  out << reports::findings_text(reports::find_findings(summary));
  for (const vocabulary::Case& c : summary.cases()) {
    const vocabulary::GroupCell* first =
        estimators.empty() ? nullptr : summary.group(c, estimators[0], 1, headline.id);
    out << "\n"
        << c.scenario << " on the " << c.plant << " plant, " << c.measurement
        << " measurement (mean ± 95 % CI over " << (first ? first->stats.n : 0) << " trials";
    if (!comparisons.empty())
      out << "; win = share of trials where the first estimator beats the other on "
          << headline.label << "; p = Wilcoxon";
    out << ")\nState |";
    for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
      if (m.scale_dependent) continue;  // NRMSE and R²: in the report's tables only
      for (std::size_t e = 0; e < estimators.size(); ++e) {
        std::string title = e == 0 ? std::string(m.label) + " " + info(estimators[e]).label
                                   : std::string(info(estimators[e]).label);
        out << ' ' << std::string(title.size() < kWidth ? kWidth - title.size() : 0, ' ') << title;
      }
      out << " |";
    }
    for (const auto& [a, b] : comparisons)
      out << " win " << info(a).name << "-" << info(b).name << "      p";
    out << "\n";
    for (int state = 1; state <= 4; ++state) {
      out << "x" << state << "    |";
      for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
        if (m.scale_dependent) continue;
        for (vocabulary::EstimatorId e : estimators)
          out << ' ' << cell(summary.group(c, e, state, m.id), m.digits, kWidth);
        out << " |";
      }
      for (const auto& [a, b] : comparisons) {
        const vocabulary::PairedCell* p = summary.pair(c, a, b, state, headline.id);
        std::ostringstream tail;
        tail << std::fixed << std::setprecision(2) << (p ? p->comparison.win_rate : NAN)
             << std::scientific << std::setprecision(1) << "  "
             << (p ? p->comparison.wilcoxon_p : NAN);
        out << "  " << tail.str();
      }
      out << "\n";
    }
  }
  out << "\nfailed trials: " << summary.failed_trials << "; diverged:";
  for (const vocabulary::DivergenceCount& d : summary.diverged)
    out << " " << d.where.label() << "/" << info(d.estimator).name << " " << d.trials;
  out << "\n";
  return out.str();
}

}  // namespace hinfmc::cli
