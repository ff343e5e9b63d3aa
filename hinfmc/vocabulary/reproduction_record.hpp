#pragma once
// What `hinfmc reproduce` produced (study/reproduction_study.hpp runs it; the reproduction
// report, reports/reproduction_report.hpp, prints it): the two seeded campaigns of the paper's
// scenarios and the evidence on the paper's gaps.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/campaign_summary.hpp"
#include "hinfmc/vocabulary/trial_rows.hpp"

namespace hinfmc::vocabulary {

/// One set of settings reproduced (paper-faithful or rigorous).
struct ReproducedSettings {
  std::string label;        ///< "paper-faithful" or "rigorous"
  std::string description;  ///< one line: formulation, normalization, EKF variant, ...
  CampaignSummary summary;  ///< the campaign summary
  /// The seeded single run: the metric rows of trial 0.
  std::vector<TrialRow> seeded_run;
  OrderedJson design;        ///< synthesis::to_json of the design used
  OrderedJson calibration;   ///< the calibration records of its tuned estimators (may be [])
  std::string campaign_dir;  ///< where its database and report are, relative to the output
};

struct ReproductionInput {
  ReproducedSettings faithful, rigorous;
  /// synthesis::to_json of LMI (21) as printed (C = I, no normalization): its status and
  /// unboundedness evidence.
  OrderedJson unnormalized_paper_lmi;
  /// γ of the paper LMI with P ⪰ I and gain bound κ, no disk: [{kappa, gamma, max_gain_norm}].
  OrderedJson kappa_sweep;
  /// The nominal vertex matrices and their operating points: [{q, A}].
  OrderedJson vertices;
  /// Lipschitz estimates (model/design.hpp LipschitzReport as JSON).
  OrderedJson lipschitz;
  /// Evidence on the first release's unfair comparison (DESIGN.md §11): {"clip": {clip,
  /// scenarios: {name: {share_outside[4], max_abs[4]}}}, "covariance_step": {paper|discrete:
  /// {trials, diverged, median_divergence_time}, q_d, r}, "paper_q_d", "matched_q_d"}.
  OrderedJson fairness;
  std::uint64_t seed = 0;
  long long trials = 0;
  double seconds = 0;  ///< wall time of the reproduction
};

}  // namespace hinfmc::vocabulary
