#pragma once
// The report of a worst-case search (`hinfmc worst-case`): its verdict against the Monte Carlo
// maximum and the certificate, the worst parameters, and two gnuplot figures — the trial at
// the worst parameters (fig/worst_trial, from series.csv) and the objective per evaluation
// (fig/history, from history.csv). Everything here is a pure function of the plain values
// handed in; the study layer computes them (study/worst_case_study.hpp).
//
// Thread safety: worst_case_report() is pure; draw_worst_case_figures() runs gnuplot and writes
// under one directory, so concurrent calls need distinct directories.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/estimator_table.hpp"

namespace hinfmc::reports {

/// The campaign's maximum of the same objective, when a campaign was compared with.
struct WorstCaseMonteCarlo {
  std::string campaign;     ///< its directory, as given
  std::int64_t trials = 0;  ///< the case's trials in it
  double max = 0;           ///< the largest objective among them
  std::int64_t max_trial = 0;
  /// The search ran on that trial's noise and its first start replayed it bit for bit.
  bool replayed_exactly = false;
};

/// The certificate's side, for the H∞ observer's L2 gain (x̂₀ = x₀) only.
struct WorstCaseCertificate {
  bool covered = false;    ///< the worst trial lies inside the certified set
  bool violation = false;  ///< covered and its L2 gain exceeds γ
  double uncertainty_norm = 0, L_phi = 0, gamma = 0, l2_gain = 0;
};

struct WorstCaseReportInput {
  std::string estimator_label;  ///< the estimator searched against ("H∞ observer")
  std::string case_label;       ///< "nlpv/short/full"
  std::string objective;        ///< "steady-rmse", "l2-gain" or "ratio"
  std::uint64_t seed = 0, noise_trial = 0;
  // The search.
  double value = 0;  ///< the worst objective found
  bool diverged = false;
  std::size_t evaluations = 0;
  std::string found_by;  ///< "start", "global" or "local"
  // The worst parameters and the trial replayed there.
  double payload = 0;  ///< kg (NaN when not searched)
  double delta_a_norm = 0, uncertainty_norm = 0;
  bool covered = false;
  double replayed_value = 0;
  std::vector<vocabulary::EstimatorId> estimators;  ///< series.csv's estimators, in order
  std::size_t samples = 0;                          ///< series.csv's rows
  std::optional<WorstCaseMonteCarlo> monte_carlo;   ///< unset without a campaign's maximum
  std::optional<WorstCaseCertificate> certificate;  ///< unset unless the objective is l2-gain
};

/// The page and what a console prints of it.
struct WorstCaseReport {
  std::string title;
  std::string verdict;           ///< the first paragraph: the worst found against the campaign's
  std::string certificate_line;  ///< one line on γ against the worst L2 gain; empty without
  std::string markdown, html;    ///< report.md and report.html
};

WorstCaseReport worst_case_report(const WorstCaseReportInput& input);

/// Draws `dir`/fig/worst_trial.{svg,png} from `dir`/series.csv and `dir`/fig/history.{svg,png}
/// from `dir`/history.csv (both already written, fig/ existing). Throws std::runtime_error when
/// gnuplot fails.
void draw_worst_case_figures(const WorstCaseReportInput& input, const std::string& dir);

}  // namespace hinfmc::reports
