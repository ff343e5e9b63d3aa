#pragma once
// The fixed-width tables `hinfmc run` prints at the end of a campaign: per case, every
// metric of every estimator (mean ± 95 % CI), then the headline metric's win rate and
// Wilcoxon p of each comparison.
#include <string>

#include "hinfmc/vocabulary/campaign_summary.hpp"

namespace hinfmc::cli {

std::string format_tables(const vocabulary::CampaignSummary& summary);

}  // namespace hinfmc::cli
