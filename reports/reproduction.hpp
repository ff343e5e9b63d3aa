#pragma once
// The reproduction of the paper's Tables 1 and 2 (`hinfmc reproduce`): every cell as
// paper value | our seeded run | our Monte Carlo mean with 95 % CI | paper value inside the
// CI?, for the paper-faithful settings and, beside them, the rigorous ones; then the
// paper's gaps and inconsistencies (DESIGN.md §6), each with what the suite did and the
// evidence. The paper's own numbers come from one data file, reports/data/paper_tables.json
// (compiled in), with their table and cell; every other number comes from the input.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hinfmc::reports {

using OrderedJson = nlohmann::ordered_json;

/// The paper's published values (reports/data/paper_tables.json).
const OrderedJson& paper_values();

/// One set of settings reproduced (paper-faithful or rigorous).
struct ReproducedSettings {
  std::string label;        ///< "paper-faithful" or "rigorous"
  std::string description;  ///< one line: formulation, normalization, EKF variant, ...
  OrderedJson summary;      ///< the campaign summary (study/campaign_summary.hpp)
  /// The seeded single run: metrics of trial 0 per scenario, {"paper-1": {"hinf":
  /// {"rmse": [4], "nrmse": [4], "r2": [4]}, "ekf": {...}}, ...}.
  OrderedJson seeded_run;
  OrderedJson design;        ///< synthesis::to_json of the design used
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
  /// Lipschitz estimates (study/design.hpp LipschitzReport as JSON).
  OrderedJson lipschitz;
  std::uint64_t seed = 0;
  long long trials = 0;
  double seconds = 0;  ///< wall time of the reproduction
};

/// Writes reproduction.md and reproduction.html into `dir`. Throws std::runtime_error when
/// a file cannot be written.
void write_reproduction(const ReproductionInput& input, const std::string& dir);

}  // namespace hinfmc::reports
