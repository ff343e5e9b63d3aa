#pragma once
// Regression baselines of seeded campaigns (`hinfmc regress`): a campaign's export rows,
// summary groups and paired comparisons and its configuration, recorded once and compared
// on every later run.
//
// Baseline file (JSON, "format": "hinfmc-baseline-2"): the campaign's name, seed, trial
// count and configuration, every export row (trial, plant, scenario, measurement, status,
// estimator, state, payload, delta_a_norm, uncertainty_norm, every metric of the
// vocabulary, diverged) and the summary's
// groups[] and paired[]. A value drifts when |now − baseline| > atol + rtol·|baseline|;
// undefined values (NaN / null) must stay undefined. Missing or extra rows are drift too; a
// row or summary cell that appears twice makes the baseline malformed (bad input).
#include <cstdint>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/campaign_summary.hpp"

namespace hinfmc::study {

inline constexpr const char* kBaselineFormat = "hinfmc-baseline-2";  // 2: measurement axis

/// The largest baseline file read_baseline() reads, in bytes (256 MiB; the shipped baselines
/// are below 1 MiB). A baseline is held in memory whole, so the size is bounded before it is
/// read: a regular file by its size, anything else (a pipe, a device) by reading at most this
/// many bytes.
inline constexpr std::uintmax_t kMaxBaselineBytes = std::uintmax_t{256} << 20;
inline constexpr const char* kMaxBaselineText = "256 MiB";

/// The baseline of the campaign in DIR (InputError for a missing or foreign database).
vocabulary::OrderedJson build_baseline(const std::string& dir);

/// Reads and checks a baseline file: InputError naming the file when it is larger than
/// kMaxBaselineBytes, not JSON, not an hinfmc baseline, or malformed.
vocabulary::OrderedJson read_baseline(const std::string& path);
/// The same from the file's text; `name` labels the messages.
vocabulary::OrderedJson parse_baseline(const std::string& text, const std::string& name);

struct Tolerance {
  double rtol = 1e-9;
  double atol = 1e-12;
};

/// Every value of `now` that drifted from `then`, one message each, naming the trial,
/// plant, scenario, estimator, state and metric (or the summary cell) and by how much.
/// InputError naming `baseline_name` when `then` is malformed.
std::vector<std::string> compare_with_baseline(const vocabulary::OrderedJson& now,
                                               const vocabulary::OrderedJson& then,
                                               const Tolerance& tolerance,
                                               const std::string& baseline_name);

}  // namespace hinfmc::study
