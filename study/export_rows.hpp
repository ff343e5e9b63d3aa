#pragma once
// The per-trial metric rows of a campaign in their canonical order, (trial, plant,
// scenario, estimator, state), without timings — what `hinfmc export` prints and what
// `hinfmc regress` compares. A failed trial is one row with an empty estimator.
#include <cstdint>
#include <string>
#include <vector>

#include "study/result_store.hpp"

namespace hinfmc::study {

struct ExportRow {
  std::int64_t trial = 0;
  std::string plant, scenario, status;
  double payload = 0, delta_a_norm = 0, l2_gain = 0;
  std::string estimator;  ///< empty for a failed trial
  std::int64_t state = 0;
  double rmse = 0, nrmse = 0, r2 = 0;
  std::int64_t diverged = 0;
  double diverged_at = 0;
  /// "trial 3 nlpv/paper-1 hinf x2": names the row in messages.
  std::string label() const;
};

std::vector<ExportRow> read_export_rows(Database& db);

/// The CSV text: a header line, then one line per row, numbers with 17 significant digits
/// ("nan" for undefined values).
std::string to_csv(const std::vector<ExportRow>& rows);

}  // namespace hinfmc::study
