#include "hinfmc/cli/summary_tables.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "hinfmc/reports/findings.hpp"

namespace hinfmc::cli {

namespace {

using vocabulary::info;

/// "  0.0123 ±0.0004" right-aligned in `width` columns; "n/a" when undefined, and "±n/a"
/// when the CI is (one trial): never a made-up ±0.
std::string cell(const vocabulary::GroupCell* g, int precision, std::size_t width) {
  std::string text = "n/a";
  if (g && !std::isnan(g->stats.mean)) {
    std::ostringstream c;
    c << std::fixed << std::setprecision(precision) << g->stats.mean << " ±";
    if (std::isnan(g->stats.ci95))
      c << "n/a";
    else
      c << g->stats.ci95;
    text = c.str();
  }
  return std::string(text.size() < width ? width - text.size() : 0, ' ') + text;
}

/// A sweep campaign's terminal summary: per case, the estimator with the lowest mean headline
/// metric at each point and state (with its mean), then the crossovers.
std::string format_sweep_tables(const vocabulary::CampaignSummary& summary) {
  const vocabulary::SweepInfo& sweep = summary.sweep;
  const vocabulary::MetricInfo& headline = info(vocabulary::kHeadlineMetric);
  std::ostringstream out;
  std::string axes;
  for (const vocabulary::SweepAxis& axis : sweep.axes)
    axes += (axes.empty() ? "" : " × ") + axis.key;
  out << "sweep over " << axes << ": " << sweep.points.size() << " points, lowest mean "
      << headline.label << " per point and state\n";
  const vocabulary::SummaryIndex index(summary);
  for (const vocabulary::Case& curve : summary.sweep_curves()) {
    out << "\n" << curve.label() << "\n";
    for (const vocabulary::SweepPoint& p : sweep.points) {
      std::ostringstream values;
      for (double v : p.values)
        values << (values.tellp() > 0 ? ", " : "") << std::setprecision(4) << v;
      out << "  " << std::setw(16) << std::left << values.str() << std::right;
      for (int state = 1; state <= 4; ++state) {
        const vocabulary::GroupCell* best = nullptr;
        for (vocabulary::EstimatorId e : summary.campaign.estimators) {
          const vocabulary::GroupCell* g =
              index.group(curve.at_point(p.index), e, state, headline.id);
          if (g && std::isfinite(g->stats.mean) && (!best || g->stats.mean < best->stats.mean))
            best = g;
        }
        std::ostringstream text;
        if (best)
          text << info(best->estimator).name << ' ' << std::scientific << std::setprecision(2)
               << best->stats.mean;
        else
          text << (p.infeasible.empty() ? "n/a" : "infeasible");
        out << "  x" << state << " " << std::setw(16) << std::left << text.str() << std::right;
      }
      out << "\n";
    }
  }
  if (sweep.axes.size() == 1) {
    out << "\ncrossovers (" << sweep.crossovers.size() << "):\n";
    for (const vocabulary::Crossover& c : sweep.crossovers)
      out << "  " << c.where.label() << " x" << c.state << " " << info(c.estimator).name << " vs "
          << info(c.reference).name << ": at " << std::setprecision(4) << c.at << " (interval "
          << (c.lo_open ? "<= " : "") << c.lo << " .. " << (c.hi_open ? ">= " : "") << c.hi
          << "); better below " << info(c.better_below).name << ", above "
          << info(c.better_above).name << "\n";
  }
  out << "\nfailed trials: " << summary.failed_trials << "\n";
  return out.str();
}

}  // namespace

std::string format_tables(const vocabulary::CampaignSummary& summary) {
  if (summary.sweep.active()) return format_sweep_tables(summary);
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
