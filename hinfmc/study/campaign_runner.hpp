#pragma once
// A Monte Carlo campaign from its configuration (DESIGN.md §8–§9): the composition of the
// pieces — design the observer, open the store (campaign_store.hpp), plan the blocks of this
// shard and resume (block_plan.hpp), and hand the engine (campaign_engine.hpp) the trial
// function and the store as its sink.
//
// Algorithm of run_campaign(config, options):
//   validate; the campaign row of this shard; on --resume reopen the store and read which
//   trial indices are done (all before any work or any write);
//   design the observer once (Ipopt, serialized) for every distinct Φ gain of the scenarios;
//   one TrialSetup per plant × scenario (the cases);
//   a new campaign's database is created only now, so bad input or an infeasible design
//   leaves nothing behind;
//   the trial function runs run_trial() on a per-thread TrialWorkspace (Simbody arm), and
//   stores trial 0's series (the representative trial);
//   SIGINT/SIGTERM during the trials end the run within one trial, after committing the
//   whole trial indices finished (a signal before the trials start has its default action).
// Every trial is a pure function of (config, seed, index), so the stored rows are
// bit-identical for any thread count, shard split, rank count or interruption.
//
// Thread safety: run_campaign() owns all threads it starts; call it from one thread.
// on_progress is called from the engine's writer thread.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "hinfmc/config/config.hpp"
#include "hinfmc/engine/block_plan.hpp"
#include "hinfmc/engine/campaign_engine.hpp"
#include "hinfmc/model/design.hpp"

namespace hinfmc::study {

class CampaignLock;

/// How far a campaign is: trial indices committed of this shard's range.
struct CampaignProgress {
  std::int64_t done = 0, total = 0;
  std::int64_t done_at_start = 0;  ///< committed before this run (resume)
  double seconds = 0;              ///< since this run started
};

struct RunOptions {
  std::string out_dir;
  int threads = 0;  ///< 0: all cores (omp_get_max_threads)
  bool resume = false;
  Shard shard;
  /// Called after every committed block (none: no progress reporting).
  std::function<void(const CampaignProgress&)> on_progress;
  /// InvalidSetting naming the field when a value is impossible.
  void validate() const;
};

enum class RunOutcome { Completed, Interrupted };

struct CampaignRunSummary {
  RunOutcome outcome = RunOutcome::Completed;
  EngineSummary engine;
  std::int64_t trials_committed = 0;  ///< in the store, this run's and earlier ones
  /// Rank 0's lock of the directory, held as long as a copy of this summary lives: the
  /// caller's summary and report are written by the same one writer (CampaignLock).
  std::shared_ptr<CampaignLock> lock;
  std::string BriefReport() const { return engine.BriefReport(); }
};

/// The cases of one configuration (a plain campaign, or one point of a sweep): its certified
/// designs, calibrations and one TrialSetup per plant × scenario × measurement.
struct PreparedCases {
  std::vector<TrialSetup> setups;
  std::vector<CaseLabel> labels;  ///< labels[i] names setups[i]
  /// The stored design entries (CampaignRecord::design_json), tagged with the sweep point.
  nlohmann::json design = nlohmann::json::array();
  /// A sweep point whose synthesis has no certified solution: the reason (its setups carry
  /// no gains and its trials are stored as failed). Empty otherwise.
  std::string infeasible;
};

/// A fixed-tuning design and, for L_phi = "payload", the interval it certifies.
struct CachedDesign {
  DesignedObserver observer;
  PayloadCertificate certificate;
  std::string failure;  ///< the SynthesisFailure's reason when the design has none
};
/// Designs by what they depend on (arm, polytope, synthesis settings, Φ gain, C): the sweep
/// points that share them solve the LMI once.
using DesignCache = std::map<std::string, CachedDesign>;

/// Designs, calibrates and sets up the cases of `config` (validated for trials). For a plain
/// campaign (sweep_point = -1) a SynthesisFailure propagates; a sweep point records it.
/// `cache`, when given, holds fixed-tuning designs across calls. The cases calibrate on
/// `threads` threads (0: OpenMP's default).
PreparedCases prepare_cases(const Config& config, std::int64_t sweep_point,
                            DesignCache* cache = nullptr, int threads = 0);

/// Runs (or resumes) the campaign into options.out_dir/results.sqlite. InputError for bad
/// input (nothing written); SynthesisFailure when no certified gains exist; StorageFailure
/// when the database cannot be written mid-run (committed blocks intact).
CampaignRunSummary run_campaign(const Config& config, const RunOptions& options);

}  // namespace hinfmc::study
