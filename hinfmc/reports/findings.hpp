#pragma once
// The findings of a campaign: what a reader needs first, derived from the typed summary only
// (one rule, shared by report.md/.html and `hinfmc run`'s stdout).
//
// First the answer (answer_paragraph()); then per plant × scenario × measurement case, on
// the headline metric (steady-state RMSE):
//   ranking   per state, the estimators by mean (with the 95 % CI), best first;
//   verdicts  per compared pair and state, with the campaign's margin δ on the paired ratio
//             of steady RMSE (statistics::margin_verdict, computed with the summary):
//             "a better" (its 95 % CI beyond the margin, the Holm-adjusted Wilcoxon p below
//             kAlpha over every pair × state of the case, the win rate agreeing), "b better",
//             "equivalent" (the CI inside [1/(1 + δ), 1 + δ]: TOST) or "inconclusive"; an
//             estimator that diverged in any trial of the case loses on every state; a pair
//             equivalent on every state is said so in one line;
//   baseline  which estimators lose to `direct` (x̂ = y, finite-difference rates) by the
//             same rule, and on which states;
//   coverage  how many trials lie inside the set the design certified.
//
// Thread safety: pure functions of their arguments.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/campaign_summary.hpp"

namespace hinfmc::reports {

/// The family-wise significance level of every verdict.
inline constexpr double kAlpha = vocabulary::kVerdictAlpha;

struct RankedEstimator {
  vocabulary::EstimatorId estimator;
  double mean = 0, ci95 = 0;
  std::int64_t n = 0;
};

struct StateRanking {
  int state = 1;
  std::vector<RankedEstimator> ranked;  ///< best first; estimators without a value last
};

enum class Verdict { FirstBetter, SecondBetter, Equivalent, Inconclusive, Undefined };

struct PairVerdict {
  vocabulary::EstimatorId first, second;
  /// Per state x1..x4.
  std::vector<Verdict> states;
  std::vector<double> holm_p, win_rate, mean_diff;  ///< per state; first − second
  std::vector<double> ratio, ratio_lo, ratio_hi;    ///< per state; first / second, 95 % CI
  std::string sentence;  ///< "H∞ vs EKF: EKF better on x2, x4; equivalent on x1; …"
};

/// The verdict of `first` against `second` on one state of case `c`, read from the stored
/// pair whichever way round the summary holds it, with its numbers oriented first/second
/// (win rate of first, mean difference first − second, ratio first/second with its CI).
struct StateJudgement {
  Verdict verdict = Verdict::Undefined;
  double holm_p = std::numeric_limits<double>::quiet_NaN();
  double win_rate = std::numeric_limits<double>::quiet_NaN();
  double mean_diff = std::numeric_limits<double>::quiet_NaN();
  double ratio = std::numeric_limits<double>::quiet_NaN(), lo = ratio, hi = ratio;
};

StateJudgement judge_state(const vocabulary::CampaignSummary& summary, const vocabulary::Case& c,
                           vocabulary::EstimatorId first, vocabulary::EstimatorId second,
                           int state);

struct CaseFindings {
  vocabulary::Case where;
  std::vector<StateRanking> ranking;
  std::vector<PairVerdict> verdicts;
  /// Per estimator other than the baseline: the states on which it loses to it (1-based).
  std::vector<std::pair<vocabulary::EstimatorId, std::vector<int>>> loses_to_baseline;
  std::int64_t trials = 0, covered = 0;
  double L_phi = 0;            ///< what this case's trials were judged against
  bool certified_set = false;  ///< L_φ enters the LMI (else the set is declared)
  /// The running H∞ observer's current-form bound: < 1 certifies it (NaN: no H∞ design).
  double current_form_bound = std::numeric_limits<double>::quiet_NaN();
  std::string best;      ///< "best by steady RMSE: x1 EKF, x2 UKF, x3 EKF, x4 UKF"
  std::string baseline;  ///< "H∞ loses to direct on x1, x3; EKF and UKF do not"
};

struct Findings {
  /// The campaign's answer in one paragraph (answer_paragraph()).
  std::string answer;
  std::vector<CaseFindings> cases;
  bool baseline_runs = false;
  double margin = 0.05;  ///< δ of the verdicts
};

Findings find_findings(const vocabulary::CampaignSummary& summary);

/// The answer a reader looks for first, in one paragraph: per group of cases tuned on the
/// same conditions (the campaign's [calibration] conditions, or a scenario's own), how the
/// first estimator fares against the best other model-based estimator of each case-state
/// (the lowest mean; `direct` only when nothing else runs) — verdict counts and the range of
/// the paired ratio — and, along a 1-D sweep, where its ranking against each flips, with the
/// interval the 95 % CIs leave. `cases` are find_findings()'s.
std::string answer_paragraph(const vocabulary::CampaignSummary& summary,
                             const std::vector<CaseFindings>& cases);

/// "x1, x3" for states {1, 3}.
std::string state_list(const std::vector<int>& states);

/// The findings as plain text for a terminal: one block per case.
std::string findings_text(const Findings& findings);

/// The coverage of one case in words ("37 of 100 trials (37 %) inside …", or why none is).
std::string coverage_sentence(const CaseFindings& c);

/// Whether the H∞ observer that runs has a certificate for its discrete current form, in
/// words; empty without an H∞ design.
std::string certificate_sentence(const CaseFindings& c);

}  // namespace hinfmc::reports
