#pragma once
// The statistical error tables of a campaign (vocabulary/campaign_summary.hpp), computed
// exactly from the stored rows: one query per case, whose rows are held in memory up to
// 250000 of them (about 20 MB), or above that one query per cell, so memory grows at most
// with one case's (or one cell's) rows, never with the time series (none are stored).
#include <string>

#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/vocabulary/campaign_summary.hpp"

namespace hinfmc::study {

/// The summary of the campaign `results` reads:
///   for every case, estimator of the campaign, state 1..4 and metric of the vocabulary:
///     statistics::summarize(the defined values, trial order)
///   for every case, comparison (first estimator vs each other), state and metric:
///     statistics::compare_paired(a, b, the metric's direction) on the same trials
///   failed trials by reason; diverged trials per case and estimator.
vocabulary::CampaignSummary summarize_campaign(const ResultReader& results);

/// Reads DIR/results.sqlite, writes DIR/summary.json atomically, returns the summary.
vocabulary::CampaignSummary write_summary(
    const std::string& dir, ResultReader::Integrity integrity = ResultReader::Integrity::Verify);

}  // namespace hinfmc::study
