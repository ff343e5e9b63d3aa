#pragma once
// The reproduction of the paper's Tables 1 and 2 (`hinfmc reproduce`): the paper's
// scenarios 1 and 2 with the paper-faithful settings and with the rigorous ones, as two
// seeded campaigns, and the evidence on the paper's gaps (DESIGN.md §6).
//
// Paper-faithful: C = I, LMI (21) (formulation "paper") with L_f = 1.289 and L_φ = 0.09,
// normalized by P ⪰ I and constrained to the Euler disk (without a normalization (21) is
// unbounded; without the disk the sampled observer diverges), the EKF exactly as printed,
// the paper's noise, an Euler-stepped nlpv plant (the paper's MATLAB loop), ΔA with
// ‖ΔA‖₂ ≤ 0.09 and no payload change (the paper has none).
// Rigorous: the bounded-real LMI with the exact L_f = 0.5 of Φ = 0.5 sin(x), the disk, the
// discrete EKF with its Q tuned on calibration trials and the RK4 plant; the same uncertainty
// and seeds. Both run the trivial baseline `direct` (x̂ = y with C = I) beside the paper's two.
#include <cstdint>
#include <string>

#include "hinfmc/base/directory_layout.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/vocabulary/reproduction_record.hpp"

namespace hinfmc::study {

struct ReproductionOptions {
  std::string out_dir;        ///< campaigns go to out_dir/paper-faithful and out_dir/rigorous
  std::int64_t trials = 200;  ///< Monte Carlo trials per scenario, >= 2
  std::uint64_t seed = 1;
  int threads = 0;      ///< 0: all cores
  bool resume = false;  ///< continue an interrupted reproduction in out_dir
  /// Throws InputError naming the field when a value is impossible.
  void validate() const;
};

Config paper_faithful_config(std::int64_t trials, std::uint64_t seed);
Config rigorous_config(std::int64_t trials, std::uint64_t seed);

/// Runs both campaigns (refusing an out_dir that already holds one unless `resume`, which
/// continues each campaign that is not finished), writes each one's summary.json, and
/// gathers everything the reproduction report prints. A signal ends it with Interrupted
/// (what was committed is kept; the message says how to resume) before any report. The
/// campaigns' own reports are the caller's to write (reports/ is not a dependency of study/).
vocabulary::ReproductionInput run_reproduction(const ReproductionOptions& options);

}  // namespace hinfmc::study
