#pragma once
// What a campaign report is drawn from: the summary, the stored designs and the per-trial
// rows the study layer read from results.sqlite (reports never reads the database).
//
// Thread safety: plain values.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/campaign_summary.hpp"
#include "hinfmc/vocabulary/series.hpp"
#include "hinfmc/vocabulary/trial_rows.hpp"

namespace hinfmc::reports {

using OrderedJson = nlohmann::ordered_json;

struct ReportInput {
  /// The campaign summary (vocabulary/campaign_summary.hpp), as written to summary.json.
  vocabulary::CampaignSummary summary;
  /// The certified synthesis results stored with the campaign (synthesis::to_json per
  /// design: formulation, gamma, L[], certificate, solver, ...).
  OrderedJson design;
  /// The metric rows the figures draw, ordered by (trial, plant, scenario, estimator, state).
  std::vector<vocabulary::TrialRow> rows;
  std::vector<vocabulary::RepresentativeTrial> representative;
  std::string title = "hinfmc campaign report";
  /// gnuplot processes drawing figures at once (one per figure); 0 = one per core. A run's
  /// `--threads` is its report's too, so `--threads 1` keeps to one core throughout.
  int threads = 0;
};

}  // namespace hinfmc::reports
