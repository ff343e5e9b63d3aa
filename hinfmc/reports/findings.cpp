#include "hinfmc/reports/findings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <tuple>

namespace hinfmc::reports {

namespace {

constexpr std::size_t kTerminalWidth = 100;
/// Stands for a space the terminal text must not break at.
constexpr char kGlue = '\x01';

using vocabulary::EstimatorId;
using vocabulary::info;

/// `value` to `digits` significant digits, shortest form ("0.003", "2.5e-05"); "n/a" for NaN.
std::string number_text(double value, int digits) {
  if (std::isnan(value)) return "n/a";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string short_number(double value) {
  return number_text(value, 3);
}

std::string names(const std::vector<EstimatorId>& estimators) {
  std::string text;
  for (std::size_t i = 0; i < estimators.size(); ++i)
    text += std::string(i == 0                       ? ""
                        : i + 1 == estimators.size() ? " and "
                                                     : ", ") +
            info(estimators[i]).label;
  return text;
}

std::int64_t diverged_in(const vocabulary::CampaignSummary& summary, const vocabulary::Case& c,
                         EstimatorId estimator) {
  std::int64_t trials = 0;
  for (const vocabulary::DivergenceCount& d : summary.diverged)
    if (d.where == c && d.estimator == estimator) trials += d.trials;
  return trials;
}

/// "±5 %" for δ = 0.05.
std::string margin_text(double margin) {
  return "±" + short_number(100 * margin) + " %";
}

}  // namespace

StateJudgement judge_state(const vocabulary::CampaignSummary& summary, const vocabulary::Case& c,
                           EstimatorId first, EstimatorId second, int state) {
  const vocabulary::MetricId metric = vocabulary::kHeadlineMetric;
  bool reversed = false;
  const vocabulary::PairedCell* p = summary.pair(c, first, second, state, metric);
  if (!p) {
    p = summary.pair(c, second, first, state, metric);
    reversed = true;
  }
  StateJudgement j;
  if (!p) return j;
  j.holm_p = p->holm_p;
  j.win_rate = reversed ? 1 - p->comparison.win_rate : p->comparison.win_rate;
  j.mean_diff = reversed ? -p->comparison.mean_diff : p->comparison.mean_diff;
  j.ratio = reversed ? 1 / p->ratio.ratio : p->ratio.ratio;
  j.lo = reversed ? 1 / p->ratio.hi : p->ratio.lo;
  j.hi = reversed ? 1 / p->ratio.lo : p->ratio.hi;
  using statistics::MarginVerdict;
  switch (p->verdict) {
    case MarginVerdict::Better:
      j.verdict = reversed ? Verdict::SecondBetter : Verdict::FirstBetter;
      break;
    case MarginVerdict::Worse:
      j.verdict = reversed ? Verdict::FirstBetter : Verdict::SecondBetter;
      break;
    case MarginVerdict::Equivalent:
      j.verdict = Verdict::Equivalent;
      break;
    case MarginVerdict::Inconclusive:
      j.verdict = Verdict::Inconclusive;
      break;
    case MarginVerdict::Undefined:
      j.verdict = Verdict::Undefined;
      break;
  }
  return j;
}

namespace {

/// The tuning conditions of case `c` as stored: its scenario's own, else [calibration]'s.
vocabulary::OrderedJson conditions_of(const vocabulary::CampaignSummary& summary,
                                      const vocabulary::Case& c) {
  const vocabulary::OrderedJson& config = summary.campaign.config;
  if (config.contains("scenario") && config["scenario"].contains(c.scenario)) {
    const auto& scenario = config["scenario"][c.scenario];
    if (scenario.contains("conditions") && scenario["conditions"] != "calibration")
      return scenario["conditions"];
  }
  if (config.contains("calibration") && config["calibration"].contains("conditions"))
    return config["calibration"]["conditions"];
  return "test";
}

std::string conditions_phrase(const vocabulary::OrderedJson& conditions) {
  if (conditions == "test") return "Tuned on the test conditions";
  if (conditions == "nominal") return "Tuned at the nominal model";
  return "Tuned on declared conditions";
}

/// "28 of 32 case-states" counts of one group.
struct VerdictCounts {
  int better = 0, worse = 0, equivalent = 0, inconclusive = 0, undefined = 0;
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -std::numeric_limits<double>::infinity();
  std::vector<EstimatorId> against;  ///< the competitors met, in order of first meeting
  int total() const { return better + worse + equivalent + inconclusive + undefined; }
};

}  // namespace

std::string answer_paragraph(const vocabulary::CampaignSummary& summary,
                             const std::vector<CaseFindings>& cases) {
  const std::vector<EstimatorId>& estimators = summary.campaign.estimators;
  if (estimators.size() < 2) return "";
  const EstimatorId first = estimators.front();
  const EstimatorId baseline = vocabulary::kBaselineEstimator;
  std::vector<vocabulary::OrderedJson> groups;
  std::vector<VerdictCounts> counts;
  for (const CaseFindings& f : cases) {
    const vocabulary::OrderedJson conditions = conditions_of(summary, f.where);
    std::size_t g = 0;
    while (g < groups.size() && groups[g] != conditions) ++g;
    if (g == groups.size()) {
      groups.push_back(conditions);
      counts.emplace_back();
    }
    VerdictCounts& n = counts[g];
    for (const StateRanking& r : f.ranking) {
      // The best other model-based estimator of the state (direct when it is the only other).
      std::optional<EstimatorId> competitor;
      for (const RankedEstimator& e : r.ranked)
        if (e.estimator != first && e.estimator != baseline && !std::isnan(e.mean)) {
          competitor = e.estimator;
          break;
        }
      if (!competitor &&
          std::find(estimators.begin(), estimators.end(), baseline) != estimators.end())
        competitor = baseline;
      if (!competitor) continue;
      if (std::find(n.against.begin(), n.against.end(), *competitor) == n.against.end())
        n.against.push_back(*competitor);
      const StateJudgement j = judge_state(summary, f.where, first, *competitor, r.state);
      switch (j.verdict) {
        case Verdict::FirstBetter:
          ++n.better;
          break;
        case Verdict::SecondBetter:
          ++n.worse;
          break;
        case Verdict::Equivalent:
          ++n.equivalent;
          break;
        case Verdict::Inconclusive:
          ++n.inconclusive;
          break;
        case Verdict::Undefined:
          ++n.undefined;
          break;
      }
      if (std::isfinite(j.ratio)) {
        n.lowest = std::min(n.lowest, j.ratio);
        n.highest = std::max(n.highest, j.ratio);
      }
    }
  }
  const std::string name = info(first).label;
  std::string text;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const VerdictCounts& n = counts[g];
    if (n.total() == 0) continue;
    std::string against;
    for (std::size_t i = 0; i < n.against.size(); ++i)
      against += std::string(i == 0                      ? ""
                             : i + 1 == n.against.size() ? " or "
                                                         : ", ") +
                 info(n.against[i]).label;
    std::string parts;
    auto add = [&](int count, const char* what) {
      if (count == 0) return;
      parts += (parts.empty() ? "" : ", ") + std::string(what) + " on " + std::to_string(count);
    };
    add(n.better, "better");
    add(n.worse, "worse");
    add(n.equivalent, "equivalent");
    add(n.inconclusive, "inconclusive");
    add(n.undefined, "undecided");
    const std::size_t points = summary.sweep.points.size();
    std::vector<std::string> notes;
    if (points > 1) notes.push_back("over the " + std::to_string(points) + " sweep points");
    if (std::isfinite(n.lowest))
      notes.push_back(name + "/best " + number_text(n.lowest, 2) + "–" + number_text(n.highest, 2));
    std::string note;
    for (const std::string& part : notes) note += (note.empty() ? " (" : "; ") + part;
    text += (text.empty() ? "" : " ") + conditions_phrase(groups[g]) + ": " + name +
            " against the best of " + against + ": " + parts + " of " + std::to_string(n.total()) +
            " case-states" + (note.empty() ? "" : note + ")") + ".";
  }
  // Along a 1-D sweep: where the first estimator's ranking against each other one flips.
  if (summary.sweep.axes.size() == 1) {
    // (curve, other, overtakes) → where, in the order met.
    std::vector<std::tuple<std::string, EstimatorId, bool>> keys;
    std::vector<std::string> flips;
    const bool several_curves = summary.sweep_curves().size() > 1;
    for (const vocabulary::Crossover& x : summary.sweep.crossovers) {
      if (x.estimator != first && x.reference != first) continue;
      const EstimatorId other = x.estimator == first ? x.reference : x.estimator;
      if (other == baseline) continue;
      const auto key = std::make_tuple(several_curves ? x.where.label() : std::string(), other,
                                       x.better_above == first);
      auto found = std::find(keys.begin(), keys.end(), key);
      if (found == keys.end()) {
        keys.push_back(key);
        flips.emplace_back();
        found = keys.end() - 1;
      }
      std::string& where = flips[static_cast<std::size_t>(found - keys.begin())];
      where += (where.empty() ? "" : ", ") + std::string("x") + std::to_string(x.state) + " at " +
               number_text(x.at, 3) + " [" + number_text(x.lo, 3) + ", " + number_text(x.hi, 3) +
               "]";
    }
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const auto& [curve, other, overtakes] = keys[k];
      text += " Along " + summary.sweep.axes[0].key + (curve.empty() ? "" : " (" + curve + ")") +
              ", " + name + (overtakes ? " overtakes " : " falls behind ") + info(other).label +
              " on " + flips[k] + ".";
    }
  }
  return text;
}

std::string state_list(const std::vector<int>& states) {
  std::string text;
  for (int s : states) text += (text.empty() ? "x" : ", x") + std::to_string(s);
  return text;
}

Findings find_findings(const vocabulary::CampaignSummary& summary) {
  const vocabulary::MetricInfo& metric = info(vocabulary::kHeadlineMetric);
  const std::vector<EstimatorId>& estimators = summary.campaign.estimators;
  const EstimatorId baseline = vocabulary::kBaselineEstimator;
  Findings findings;
  findings.margin = summary.campaign.margin;
  findings.baseline_runs =
      std::find(estimators.begin(), estimators.end(), baseline) != estimators.end();
  for (const vocabulary::Case& c : summary.cases()) {
    CaseFindings f;
    f.where = c;
    for (const vocabulary::CoverageCount& count : summary.coverage)
      if (count.where == c)
        f.trials = count.trials, f.covered = count.covered, f.L_phi = count.L_phi,
        f.certified_set = count.certified_set, f.current_form_bound = count.current_form_bound;
    // Where the observer that runs has no certificate, its name says so in every verdict.
    const bool uncertified = f.current_form_bound >= 1;
    const auto label = [&](EstimatorId e) {
      return std::string(info(e).label) +
             (e == EstimatorId::Hinf && uncertified ? " (uncertified)" : "");
    };

    // Ranking per state by the mean; a diverged estimator ranks last (its mean leaves out the
    // trials it diverged in, so it cannot be compared on equal terms).
    std::map<EstimatorId, bool> diverged;  // once per case, not per comparison of the sort
    for (EstimatorId e : estimators) diverged[e] = diverged_in(summary, c, e) > 0;
    std::string best;
    for (int state = 1; state <= 4; ++state) {
      StateRanking ranking{state, {}};
      for (EstimatorId e : estimators) {
        const vocabulary::GroupCell* g = summary.group(c, e, state, metric.id);
        ranking.ranked.push_back({e, g ? g->stats.mean : std::nan(""),
                                  g ? g->stats.ci95 : std::nan(""), g ? g->stats.n : 0});
      }
      const bool lower_better = metric.better == statistics::Better::Lower;
      std::stable_sort(ranking.ranked.begin(), ranking.ranked.end(),
                       [&](const RankedEstimator& a, const RankedEstimator& b) {
                         const bool a_out = std::isnan(a.mean) || diverged.at(a.estimator);
                         const bool b_out = std::isnan(b.mean) || diverged.at(b.estimator);
                         if (a_out != b_out) return b_out;
                         if (a_out) return false;
                         return lower_better ? a.mean < b.mean : a.mean > b.mean;
                       });
      if (!ranking.ranked.empty() && !std::isnan(ranking.ranked.front().mean))
        best += std::string(best.empty() ? "" : ", ") + "x" + std::to_string(state) + " " +
                info(ranking.ranked.front().estimator).label;
      f.ranking.push_back(std::move(ranking));
    }
    f.best = "lowest mean " + std::string(metric.label) + ": " + (best.empty() ? "none" : best);

    // Verdicts for each compared pair.
    for (const auto& [first, second] : summary.comparisons()) {
      PairVerdict v{first, second, {}, {}, {}, {}, {}, {}, {}, {}};
      std::vector<int> first_better, second_better, equivalent, inconclusive, undefined;
      for (int state = 1; state <= 4; ++state) {
        const StateJudgement j = judge_state(summary, c, first, second, state);
        v.states.push_back(j.verdict);
        v.holm_p.push_back(j.holm_p);
        v.win_rate.push_back(j.win_rate);
        v.mean_diff.push_back(j.mean_diff);
        v.ratio.push_back(j.ratio);
        v.ratio_lo.push_back(j.lo);
        v.ratio_hi.push_back(j.hi);
        (j.verdict == Verdict::FirstBetter    ? first_better
         : j.verdict == Verdict::SecondBetter ? second_better
         : j.verdict == Verdict::Equivalent   ? equivalent
         : j.verdict == Verdict::Inconclusive ? inconclusive
                                              : undefined)
            .push_back(state);
      }
      const std::string a = label(first), b = label(second);
      if (equivalent.size() == v.states.size()) {
        v.sentence = a + " and " + b + " are equivalent on every state (within " +
                     margin_text(findings.margin) + ").";
        f.verdicts.push_back(std::move(v));
        continue;
      }
      std::vector<std::string> parts;
      if (!first_better.empty()) parts.push_back(a + " better on " + state_list(first_better));
      if (!second_better.empty()) parts.push_back(b + " better on " + state_list(second_better));
      if (!equivalent.empty()) parts.push_back("equivalent on " + state_list(equivalent));
      if (!inconclusive.empty()) parts.push_back("inconclusive on " + state_list(inconclusive));
      if (!undefined.empty()) parts.push_back("undefined on " + state_list(undefined));
      std::string sentence = a + " vs " + b + ": ";
      for (std::size_t i = 0; i < parts.size(); ++i) sentence += (i ? "; " : "") + parts[i];
      v.sentence = sentence + ".";
      f.verdicts.push_back(std::move(v));
    }

    // The baseline check, by the same rule.
    if (findings.baseline_runs) {
      std::vector<EstimatorId> fine;
      std::vector<std::string> losers;
      for (EstimatorId e : estimators) {
        if (e == baseline) continue;
        std::vector<int> lost;
        for (int state = 1; state <= 4; ++state) {
          if (judge_state(summary, c, e, baseline, state).verdict == Verdict::SecondBetter)
            lost.push_back(state);
        }
        if (lost.empty())
          fine.push_back(e);
        else
          losers.push_back(std::string(info(e).label) + " (" + state_list(lost) + ")");
        f.loses_to_baseline.emplace_back(e, lost);
      }
      std::string text;
      for (std::size_t i = 0; i < losers.size(); ++i)
        text += std::string(i == 0 ? "" : i + 1 == losers.size() ? " and " : ", ") + losers[i];
      f.baseline = losers.empty() ? "no estimator loses to " + std::string(info(baseline).label)
                                  : text + " lose" + (losers.size() == 1 ? "s" : "") + " to " +
                                        info(baseline).label;
      if (!losers.empty() && !fine.empty())
        f.baseline += "; " + names(fine) + (fine.size() == 1 ? " does" : " do") + " not";
    }
    findings.cases.push_back(std::move(f));
  }
  findings.answer = answer_paragraph(summary, findings.cases);
  return findings;
}

std::string coverage_sentence(const CaseFindings& c) {
  if (c.where.plant == "multibody")
    return "0 of " + std::to_string(c.trials) + " trials inside the " +
           (c.certified_set ? "certified" : "declared") +
           " set: the multibody arm is not the LMI's model.";
  if (c.trials == 0) return "no trial ran.";
  const double share = 100.0 * static_cast<double>(c.covered) / static_cast<double>(c.trials);
  const std::string counted = std::to_string(c.covered) + " of " + std::to_string(c.trials) +
                              " trials (" + short_number(share) + " %) inside the ";
  if (!c.certified_set)  // bounded-real: ΔA·x is a disturbance, L_φ no constraint of the LMI
    return counted + "declared set (L_φ = " + short_number(c.L_phi) + ", not in the LMI).";
  return counted +
         "certified set (max_i ‖A_i(trial) − A_i‖₂ + ‖ΔA‖₂ ≤ L_φ = " + short_number(c.L_phi) + ").";
}

std::string certificate_sentence(const CaseFindings& c) {
  if (std::isnan(c.current_form_bound)) return "";
  if (c.current_form_bound < 1)
    return "H∞ certified in its discrete current form (bound " +
           short_number(c.current_form_bound) + " < 1).";
  return "H∞ uncertified: no certificate for its discrete current form (bound " +
         short_number(c.current_form_bound) + " ≥ 1).";
}

namespace {

/// `text` (one line) wrapped at `width` columns (counted in code points) on spaces, its
/// continuation lines indented by its own indent plus `hanging` spaces.
std::string wrapped_text(const std::string& text, std::size_t width, std::size_t hanging = 0) {
  const auto columns = [](const std::string& s) {
    std::size_t n = 0;
    for (unsigned char ch : s) n += (ch & 0xC0) != 0x80;
    return n;
  };
  const std::size_t indent = text.find_first_not_of(' ');
  if (indent == std::string::npos) return text + "\n";
  const std::string lead(indent, ' '), continuation(indent + hanging, ' ');
  std::string out, line = lead, word;
  auto flush_word = [&] {
    if (word.empty()) return;
    const bool fresh = line.size() == lead.size() || line == continuation;
    if (!fresh && columns(line) + 1 + columns(word) > width) {
      out += line + "\n";
      line = continuation;
    }
    line += (line.size() == lead.size() && out.empty()) || line == continuation ? word : " " + word;
    word.clear();
  };
  for (std::size_t i = indent; i < text.size(); ++i) {
    if (text[i] == ' ') {
      flush_word();
    } else {
      word += text[i];
    }
  }
  flush_word();
  return out + line + "\n";
}

/// Every line of `text` wrapped so (wrapped_text()).
std::string wrapped_lines(const std::string& text, std::size_t width, std::size_t hanging) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end == std::string::npos ? end : end - start);
    out += line.empty() ? "\n" : wrapped_text(line, width, hanging);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

}  // namespace

std::string findings_text(const Findings& findings) {
  const vocabulary::MetricInfo& metric = info(vocabulary::kHeadlineMetric);
  std::string out = "Findings (" + std::string(metric.label) +
                    " mean ± 95 % CI; verdicts: paired ratio, margin " +
                    margin_text(findings.margin) + ", Holm, alpha 0.05)\n";
  if (!findings.answer.empty()) out += "\n" + wrapped_text(findings.answer, kTerminalWidth);
  for (const CaseFindings& c : findings.cases) {
    // "x4 adaptive EKF" stays on one line.
    std::string best = c.best;
    for (std::size_t at = best.find(" x"); at != std::string::npos; at = best.find(" x", at + 1)) {
      const std::size_t end = best.find(',', at);
      std::replace(
          best.begin() + static_cast<std::ptrdiff_t>(at) + 1,
          end == std::string::npos ? best.end() : best.begin() + static_cast<std::ptrdiff_t>(end),
          ' ', kGlue);
    }
    out += "\n" + c.where.label() + ": " + best + "\n";
    for (const StateRanking& r : c.ranking) {
      out += "  x" + std::to_string(r.state) + ":";
      for (std::size_t i = 0; i < r.ranked.size(); ++i) {
        // One estimator's entry does not break across lines (kGlue joins its words).
        std::string entry = std::string(info(r.ranked[i].estimator).label) + " " +
                            short_number(r.ranked[i].mean) + " ±" +
                            number_text(r.ranked[i].ci95, 2);  // a CI to two digits
        std::replace(entry.begin(), entry.end(), ' ', kGlue);
        out += std::string(i ? " <" : "") + " " + entry;
      }
      out += "\n";
    }
    for (const PairVerdict& v : c.verdicts) out += "  " + v.sentence + "\n";
    if (findings.baseline_runs) out += "  baseline: " + c.baseline + ".\n";
    out += "  coverage: " + coverage_sentence(c) + "\n";
    if (const std::string s = certificate_sentence(c); !s.empty())
      out += "  certificate: " + s + "\n";
  }
  // A terminal is 100 columns: a longer line (six estimators' ranking, a long case name)
  // continues under itself, indented.
  out = wrapped_lines(out, kTerminalWidth, 4);
  std::replace(out.begin(), out.end(), kGlue, ' ');
  return out;
}

}  // namespace hinfmc::reports
