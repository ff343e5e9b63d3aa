#pragma once
// Calibration: the free parameters of every estimator that asks for it — the filters' Q
// (`noise = "tuned"`) and the H∞ observer's disk radius, decay rate α and noise weight
// (`[hinf] tuning = "calibrated"`) — chosen by one rule on one set of calibration trials
// (CalibrationSettings, README "Calibration"), so that tuning is fair both ways.
//
// Algorithm of Calibrator::calibrate(setup, phi_gain), for one (plant, scenario) case:
//   candidates: each q_d of the grid for each tuned filter (a diagonal Q_d: q_j all equal to
//               it); each (r, α, w) of [hinf]'s grids
//               for a calibrated observer — a full synthesis, discarded unless its LMI is
//               certified and its current-form error map is a contraction (current_form_bound)
//   for i = 0 .. trials−1: one trial (seed, kCalibrationFirstIndex + i) of the case (nlpv:
//               four to a batch, model/trial.hpp; the same numbers as one at a time), every
//               candidate on the same plant trajectory and measurements
//   criterion:  mean over the trials of Σ_j w_j mean_{t >= from} (x_j − x̂_j)² (w_j = 1 for
//               "sum", 1/s_j² with the case's state scales for "normalized"); a candidate
//               that diverges in any trial is out; per estimator, the smallest wins (within
//               0.1 %: a tie, to the candidate tried first)
//   search:     while an estimator's best sits on an edge of what was tried along an axis
//               (the others as it has them), or has an untried one-step neighbour there,
//               more points are tried on the same trials (next_points: steps doubling
//               outward, halving inward) — past the grid's edge this extends the grid, and
//               for a diagonal Q_d, whose q_j start equal, it is a compass search on the log
//               lattice — until every best is a lattice minimum or at a hard limit (guards:
//               kMaxExtensionSteps beyond the grid, kMaxSearchRounds rounds); the plant steps
//               in the first round only and is replayed after (PlantRecording)
//   the setup's filters get their q_d, the observer its gains; the record says what was
//   tried, what each candidate scored and what was chosen.
// The campaign's trials have indices < kMaxTrials, so no calibration trial is one of them.
//
// Thread safety: calibrate() may run for different setups on several threads at once: the
// design cache is guarded, and the synthesis inside is serialized by the synthesis layer.
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <tuple>

#include "hinfmc/config/config.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/trial.hpp"

namespace hinfmc::study {

/// What one case's calibration chose, with the evidence; stored with the campaign's design.
struct CalibrationOutcome {
  nlohmann::json record;  ///< {"plant", "scenario", "trials", "from", "ekf"/"ukf"/"hinf": ...}
  /// The chosen H∞ design when the observer was calibrated.
  std::optional<DesignedObserver> hinf_design;
};

class Calibrator {
 public:
  explicit Calibrator(const Config& config) : config_(config) {}

  /// Calibrates `setup` (a case of `config`'s campaign, with Φ gain `phi_gain`) in place.
  /// Throws SynthesisFailure when no candidate of an estimator survives the calibration.
  CalibrationOutcome calibrate(TrialSetup& setup, double phi_gain);

 private:
  /// Φ gain, r, α, w and the C the gains are for.
  using DesignKey = std::tuple<double, double, double, double, Measurement>;
  /// The certified design for the key, or nothing when the synthesis failed (cached).
  const std::optional<DesignedObserver>& design(const DesignKey& key);

  const Config& config_;
  std::mutex designs_mutex_;  ///< guards designs_ (its elements never move once inserted)
  std::map<DesignKey, std::optional<DesignedObserver>> designs_;
};

}  // namespace hinfmc::study
