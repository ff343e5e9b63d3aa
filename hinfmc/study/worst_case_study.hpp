#pragma once
// The worst-case study (`hinfmc worst-case`): the search of worst_case.hpp run on one case of a
// configuration, compared with the Monte Carlo maximum of a campaign of that configuration and,
// for the H∞ observer's L2 gain, with the certified γ.
//
// Algorithm of run_worst_case_study(request):
//   set up the case (design, calibration) from request.case_config;
//   the box: the configuration's uncertainty set, or with certified_set the set the design
//     certifies (nominal payload, ‖ΔA₀‖₂ <= L_φ);
//   with a campaign: rank its trials of the case by the objective, recomputed from their stored
//     metrics through worst_case_objective() (rank_trials);
//   the noise: request.noise_trial, else the campaign's worst trial, else trial 0; the starts:
//     the sampled payload and ΔA₀ of the campaign's `starts` worst trials (the first replays the
//     campaign's maximum bit for bit when the noise is its trial's);
//   search_worst_case(); replay the trial at the worst parameters with its series;
//   the certificate's verdict (certificate_verdict) and the contents of worst_case.json,
//   history.csv and series.csv.
// Deterministic: the same request gives the same summary, bit for bit.
//
// Thread safety: run_worst_case_study() runs on the calling thread and, like
// search_worst_case(), wants to be the only search of the process for bit-identical results.
// rank_trials() and certificate_verdict() are pure.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hinfmc/base/output.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/study/worst_case.hpp"
#include "hinfmc/vocabulary/campaign_summary.hpp"
#include "hinfmc/vocabulary/trial_rows.hpp"

namespace hinfmc::study {

/// `config` narrowed to one case (plant, scenario, measurement) and to the estimators the
/// objective of `settings` needs (each runs independently of the others): the configuration a
/// worst-case search sets up. Not validated here.
Config worst_case_config(const Config& config, PlantKind plant, const std::string& scenario,
                         Measurement measurement, const WorstCaseSettings& settings);

struct WorstCaseRequest {
  /// The configuration as given (its seed, arm and uncertainty set; a campaign compared with
  /// must have been run with it, up to its trial count). Not a sweep.
  Config config;
  /// worst_case_config() of `config` for the case, validated for trials.
  Config case_config;
  /// The case's names, as the store writes them (Monte Carlo rows are matched on them).
  vocabulary::Case where;
  /// The estimator, objective, state, budget and initial error; its box, starts and
  /// noise_trial are set by the study (see the algorithm).
  WorstCaseSettings settings;
  /// Search inside the certified set (nominal payload, ‖ΔA₀‖₂ <= the design's L_φ): nlpv only,
  /// and not with a campaign (whose trials lie outside it).
  bool certified_set = false;
  /// A campaign directory of `config` to compare with; empty: none.
  std::string campaign_dir;
  /// How many of the campaign's worst trials start the search, >= 0.
  std::int64_t starts = 3;
  /// The trial index whose noise every evaluation uses; unset: the campaign's worst trial,
  /// else 0.
  std::optional<std::uint64_t> noise_trial;
};

/// One stored trial of the case and its objective.
struct RankedTrial {
  std::int64_t trial = 0;
  double value = 0;  ///< worst_case_objective() of its stored metrics (+∞: diverged)
};

/// The Monte Carlo side of the comparison.
struct MonteCarloRanking {
  /// Worst first; equal values keep the trials' order; trials with an undefined (NaN)
  /// objective are left out.
  std::vector<RankedTrial> ranked;
  std::int64_t trials = 0;  ///< the case's trials with an estimator's row, ranked or not
  const RankedTrial* worst() const { return ranked.empty() ? nullptr : &ranked.front(); }
};

/// Ranks the trials of `where` among `rows` (a campaign's metric rows: one per trial,
/// estimator and state; rows of other cases and failed trials are skipped) by
/// worst_case_objective(): per trial, each estimator's steady RMSE per state (+∞ when it
/// diverged) and the trial's L2 gain.
MonteCarloRanking rank_trials(const std::vector<vocabulary::TrialRow>& rows,
                              const vocabulary::Case& where, const WorstCaseSettings& settings);

/// rank_trials() of the campaign in `dir`. InputError naming --campaign and `dir` when it is not
/// a campaign of `config` (up to its trial count), is a sweep, or holds no trial of `where`.
MonteCarloRanking rank_campaign_trials(const std::string& dir, const Config& config,
                                       const vocabulary::Case& where,
                                       const WorstCaseSettings& settings);

/// What the certificate says about the replayed worst trial: γ bounds the empirical L2 gain of
/// the H∞ observer (x̂₀ = x₀) on trials inside the certified set.
struct CertificateVerdict {
  bool applies = false;    ///< the objective is the L2 gain and the trial is covered
  bool violation = false;  ///< it applies and the (finite) L2 gain exceeds γ
};
CertificateVerdict certificate_verdict(WorstCaseObjective objective, const TrialResult& replay,
                                       double gamma);

struct WorstCaseSummary {
  TrialSetup setup;               ///< the case as searched (its estimators, γ, L_φ, scenario)
  WorstCaseSettings settings;     ///< as searched: the box, the starts, the noise trial
  MonteCarloRanking monte_carlo;  ///< empty without a campaign
  WorstCaseResult found;
  TrialResult replay;         ///< the trial at the worst parameters, replayed with its series
  double replayed_value = 0;  ///< worst_case_objective() of `replay`
  double delta_a_norm = 0;    ///< ‖ΔA₀‖₂ of the worst parameters
  /// The search's first start is the campaign's worst trial under its own noise and gave its
  /// value bit for bit.
  bool replayed_monte_carlo_max = false;
  bool has_design = false;  ///< the case ran the H∞ observer, so γ and L_φ are its design's
  CertificateVerdict certificate;
  Json json;                ///< worst_case.json
  std::string history_csv;  ///< history.csv: evaluation,stage,value,best
  std::string series_csv;   ///< series.csv: the replayed trial's time series
};

/// Runs the study (see the algorithm). InputError for a request the case cannot serve (the
/// certified set off the nlpv plant, a campaign with the certified set or of another
/// configuration) or a search whose every evaluation failed; SynthesisFailure when the case has
/// no certified design.
WorstCaseSummary run_worst_case_study(const WorstCaseRequest& request);

}  // namespace hinfmc::study
