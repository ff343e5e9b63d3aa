#pragma once
// The worst-case search: the uncertainty that makes one estimator do worst, found by an
// optimizer instead of hoped for in a Monte Carlo sample.
//
// The objective is a deterministic function of the uncertainty: one trial of a case, with
// the noise streams of a fixed trial index (`noise_trial`) and the uncertainty set by
// the parameters θ (TrialOverride), maximized over the box
//   payload ∈ [payload_lo, payload_hi]           (fixed when lo = hi)
//   s ∈ [0, 1], g ∈ [−1, 1]^16:   ΔA₀ = s · bound · G / ‖G‖₂,  G = reshape(g) (row-major)
//                                  so ‖ΔA₀‖₂ = s · bound exactly (ΔA₀ = 0 when G = 0)
//   e ∈ [−r, r]^4 (r = initial_error > 0):  x̂₀ = x₀ + e   (else x̂₀ as the objective needs)
//
// Algorithm of search_worst_case(setup, seed, settings):
//   evaluate each given start (e.g. the Monte Carlo campaign's worst trials: their sampled
//   payload and ΔA₀) under the noise of `noise_trial` — a start whose own trial index is
//   noise_trial replays that Monte Carlo trial bit for bit; the others are starting points
//   only — then
//   global stage: NLopt GN_CRS2_LM (controlled random search with local mutation, seeded by
//   `seed`) over the box, on global_share of the evaluation budget;
//   local stage: NLopt LN_BOBYQA from the best point so far and from each start's θ, sharing
//   the rest of the budget;
//   the worst case is the largest objective value of every evaluation; an estimator that
//   diverges is the worst possible outcome and ends the search at once. An empty box (fixed
//   payload, no ΔA, no initial error) without starts is evaluated once, at its one point.
// Every step is deterministic, so the result is reproducible bit for bit from (setup, seed,
// settings).
//
// Thread safety: search_worst_case() runs on the calling thread; it may be called from
// several threads with distinct workspaces (NLopt's seed is process-global, so callers that
// want bit-identical results run one search at a time).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hinfmc/model/trial.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"

namespace hinfmc::study {

enum class WorstCaseObjective {
  SteadyRmse,  ///< the estimator's steady-state RMSE (one state, or √Σ over the four)
  L2Gain,      ///< the H∞ observer's empirical L2 gain (x̂₀ = x₀)
  RmseRatio,   ///< its steady-state RMSE over another estimator's (`versus`)
};
/// "steady-rmse", "l2-gain", "ratio".
std::string to_string(WorstCaseObjective objective);

struct WorstCaseSettings {
  vocabulary::EstimatorId estimator = vocabulary::EstimatorId::Hinf;
  std::optional<vocabulary::EstimatorId> versus;  ///< RmseRatio: the denominator
  WorstCaseObjective objective = WorstCaseObjective::SteadyRmse;
  int state = 0;                   ///< 1..4, or 0: √(Σ_j steady_rmse_j²) over the four states
  std::int64_t evaluations = 500;  ///< the objective's evaluation budget, >= 20
  double global_share = 0.6;       ///< of the budget, for the global stage
  std::uint64_t noise_trial = 0;   ///< the trial index whose noise streams every evaluation uses
  double payload_lo = 0, payload_hi = 0;  ///< kg
  double delta_a_bound = 0;               ///< ‖ΔA₀‖₂ <= this
  double initial_error = 0;               ///< r of the x̂₀ box; 0 keeps the scenario's x̂₀
  /// Exact starting points (e.g. the campaign's worst trials), each evaluated first.
  std::vector<TrialOverride> starts;
  /// InvalidSetting naming the field when a value is impossible.
  void validate() const;
};

/// One objective evaluation, in the order they ran.
struct WorstCaseEvaluation {
  std::int64_t evaluation = 0;
  std::string stage;  ///< "start", "global" or "local"
  double value = 0;   ///< the objective (+∞ when the estimator diverged)
  double best = 0;    ///< the largest value so far
};

struct WorstCaseResult {
  double value = 0;       ///< the worst objective found
  TrialOverride worst;    ///< where
  std::string found_by;   ///< "start 2", "global" or "local"
  TrialResult trial;      ///< the trial at the worst parameters (replayed)
  bool diverged = false;  ///< the estimator diverged there
  std::vector<WorstCaseEvaluation> history;
  double best_start = 0;  ///< the largest objective among the starts (NaN without starts)
  std::string global_status, local_status;  ///< NLopt's result codes, as text
};

/// The objective of one trial's result (+∞ when an estimator it needs diverged, NaN when
/// undefined: an L2 gain without x̂₀ = x₀, a zero denominator).
double worst_case_objective(const TrialResult& result, const WorstCaseSettings& settings);

/// Searches the case `setup` (whose estimators must include the ones the objective needs).
/// InputError when every evaluation failed (the plant itself left its envelope everywhere).
WorstCaseResult search_worst_case(const TrialSetup& setup, std::uint64_t seed,
                                  const WorstCaseSettings& settings, TrialWorkspace& workspace);

}  // namespace hinfmc::study
