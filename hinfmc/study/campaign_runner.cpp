#include "hinfmc/study/campaign_runner.hpp"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/engine/mpi_context.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
#include "hinfmc/model/calibration.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/store/campaign_store.hpp"
#include "hinfmc/store/result_store.hpp"
#include "hinfmc/study/version.hpp"
#include "hinfmc/synthesis/json.hpp"
#include "hinfmc/vocabulary/series.hpp"

namespace hinfmc::study {

namespace {

constexpr std::int64_t kMaxStoredSeriesSamples = 20000;

// Set by the handler, read by every engine thread: a lock-free atomic is both async-signal
// safe and free of data races.
std::atomic<int> g_interrupted{0};
static_assert(std::atomic<int>::is_always_lock_free);
extern "C" void on_interrupt(int) {
  g_interrupted.store(1);
}

/// Restores the previous SIGINT/SIGTERM handlers on scope exit.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted.store(0);
    previous_int_ = std::signal(SIGINT, on_interrupt);
    previous_term_ = std::signal(SIGTERM, on_interrupt);
  }
  ~InterruptGuard() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

/// The vocabulary's series row of one sample; NaN for the estimators the trial does not run.
vocabulary::SeriesRow series_row(const Sample& s) {
  vocabulary::SeriesRow row;
  row.fill(std::numeric_limits<double>::quiet_NaN());
  row[vocabulary::kSeriesTime] = s.t;
  for (int j = 0; j < sim::kStates; ++j) {
    row[vocabulary::series_truth(j)] = s.x[j];
    for (const vocabulary::EstimatorInfo& e : vocabulary::kEstimators)
      if (const sim::State* estimate = s.estimates[vocabulary::index_of(e.id)])
        row[vocabulary::series_estimate(e.id, j)] = (*estimate)[j];
  }
  return row;
}

/// The engine's sink: the campaign's store (rank 0 only; other ranks never commit).
class StoreSink final : public ResultSink {
 public:
  explicit StoreSink(ResultStore* store) : store_(store) {}
  void write_block(const std::vector<TrialRecord>& records) override {
    if (!store_) throw std::logic_error("StoreSink: this rank has no store");
    store_->write_block(records);
  }

 private:
  ResultStore* store_;
};

}  // namespace

namespace {

/// A stored design: the synthesis result with its Φ gain, C and current-form bound.
nlohmann::json design_entry(const DesignedObserver& observer, double phi_gain,
                            Measurement measurement) {
  nlohmann::json entry = synthesis::to_json(observer.result);
  entry["phi_gain"] = phi_gain;
  entry["measurement"] = to_string(measurement);
  entry["current_form_bound"] = std::isfinite(observer.current_form_bound)
                                    ? nlohmann::json(observer.current_form_bound)
                                    : nlohmann::json(nullptr);
  entry["current_form_norm"] = observer.current_form_norm;
  return entry;
}

/// The certified designs of one configuration and its trial setups; throws SynthesisFailure
/// when a design has no certified solution.
void design_cases(const Config& config, std::int64_t sweep_point, PreparedCases& prepared,
                  DesignCache* cache, int threads) {
  const CampaignSettings& campaign = config.campaign;
  std::vector<Scenario> scenarios;
  for (const std::string& name : campaign.scenarios)
    scenarios.push_back(find_scenario(name, config.scenarios));
  // Design once per distinct Φ gain and measurement (Ipopt runs serialized inside). A
  // campaign without the H∞ observer solves no LMI (its trials need only the vertices); a
  // calibrated observer is designed per case by the calibration instead. L_phi = "payload"
  // is resolved first: the L_φ covering the payload range, or the largest certifiable part.
  // The payload range a design covers is the tuning conditions' (what the designer was told),
  // as for every other tuned choice; the trials then test it on the test conditions.
  const std::vector<Measurement> measurements = config.campaign_measurements();
  Config designer = config;
  designer.uncertainty = config.tuning_uncertainty();
  Config effective = config;
  std::optional<PayloadCertificate> payload_certificate;
  if (config.synthesis.L_phi_from_payload) {
    const auto [lo, hi] = payload_range(designer.uncertainty);
    effective.synthesis.L_phi_from_payload = false;
    effective.synthesis.L_phi = payload_L_phi(designer, lo, hi);
  }
  std::map<std::pair<double, Measurement>, DesignedObserver> designs;
  const DesignedObserver no_gains = vertices_only(config);
  // What a design depends on: the arm and its polytope, the synthesis settings, the Φ gain
  // and C (and the payload range when L_φ covers it). Sweep points that share them share
  // the design instead of solving the same LMI again.
  const nlohmann::json settings = to_json(designer);
  auto cached = [&](double phi_gain, Measurement measurement, auto&& design) {
    if (!cache) return design();
    nlohmann::json key = {settings["arm"], settings["polytope"], settings["synthesis"], phi_gain,
                          to_string(measurement)};
    if (config.synthesis.L_phi_from_payload) key.push_back(settings["uncertainty"]);
    // A design that failed is cached as its failure: the points sharing it fail the same way
    // (and an entry is only ever made from a finished design or a failure, never empty).
    const std::string id = key.dump();
    const auto found = cache->find(id);
    if (found != cache->end()) {
      if (!found->second.failure.empty()) throw SynthesisFailure(found->second.failure);
      return found->second;
    }
    try {
      return cache->emplace(id, design()).first->second;
    } catch (const SynthesisFailure& failure) {
      CachedDesign failed;
      failed.failure = failure.what();
      cache->emplace(id, failed);
      throw;
    }
  };
  if (runs_hinf(config) && config.settings<HinfSettings>().tuning_mode == HinfTuning::Fixed)
    for (Measurement measurement : measurements)
      for (const Scenario& scenario : scenarios) {
        const auto key = std::make_pair(scenario.phi_gain, measurement);
        if (designs.count(key)) continue;
        if (config.synthesis.L_phi_from_payload) {
          const CachedDesign design = cached(scenario.phi_gain, measurement, [&] {
            CachedDesign d;
            d.observer =
                design_for_payload(designer, measurement, scenario.phi_gain, d.certificate);
            return d;
          });
          const PayloadCertificate& certificate = design.certificate;
          designs.emplace(key, design.observer);
          // Each case's trials are judged against its own design's L_φ; the record keeps
          // the smallest certified one (what every design holds).
          if (!payload_certificate ||
              certificate.certified_L_phi < payload_certificate->certified_L_phi)
            payload_certificate = certificate;
          effective.synthesis.L_phi = payload_certificate->certified_L_phi;
        } else {
          designs.emplace(key, cached(scenario.phi_gain, measurement, [&] {
                                 CachedDesign d;
                                 d.observer =
                                     design_observer(config, measurement, scenario.phi_gain);
                                 return d;
                               }).observer);
        }
      }
  for (const auto& [key, observer] : designs)
    prepared.design.push_back(design_entry(observer, key.first, key.second));
  // What a trial's coverage is judged against (model/trial.hpp: TrialResult::covered).
  nlohmann::json coverage = {
      {"L_phi", effective.synthesis.L_phi},
      {"formulation",
       config.synthesis.formulation == synthesis::Formulation::Paper ? "paper" : "bounded-real"},
      {"payload_certificate", nullptr}};
  if (payload_certificate) {
    const PayloadCertificate& c = *payload_certificate;
    coverage["payload_certificate"] = {{"payload_range", {c.payload_lo, c.payload_hi}},
                                       {"wanted_L_phi", c.wanted_L_phi},
                                       {"feasible", c.feasible},
                                       {"certified_payload", {c.certified_lo, c.certified_hi}},
                                       {"certified_L_phi", c.certified_L_phi},
                                       {"note", c.formulation_note}};
  }
  prepared.design.push_back({{"coverage", coverage}});
  // Calibration (tuned noise, calibrated H∞) per case, on trials disjoint from the campaign's;
  // its records follow the designs in the stored design list.
  Calibrator calibrator(effective);
  nlohmann::json calibrations = nlohmann::json::array();
  const std::size_t first_case = prepared.setups.size();
  std::vector<double> phi_gains;
  for (PlantKind plant : campaign.plants)
    for (const Scenario& scenario : scenarios)
      for (Measurement measurement : measurements) {
        const auto found = designs.find(std::make_pair(scenario.phi_gain, measurement));
        prepared.setups.push_back(
            make_trial_setup(effective, scenario, plant,
                             found == designs.end() ? no_gains : found->second, measurement));
        prepared.labels.push_back(
            {to_string(plant), scenario.name, to_string(measurement), sweep_point});
        phi_gains.push_back(scenario.phi_gain);
      }
  if (needs_calibration(config)) {
    // The cases calibrate independently (each on its own trials), so they share the cores;
    // the outcomes are kept in case order and the first failure in that order is reported,
    // so the result does not depend on the threads.
    const auto count = static_cast<std::int64_t>(phi_gains.size());
    std::vector<CalibrationOutcome> outcomes(phi_gains.size());
    std::vector<std::exception_ptr> failures(phi_gains.size());
    const int workers = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(workers)
    for (std::int64_t i = 0; i < count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      try {
        outcomes[k] = calibrator.calibrate(prepared.setups[first_case + k], phi_gains[k]);
      } catch (...) {
        failures[k] = std::current_exception();
      }
    }
    for (const std::exception_ptr& failure : failures)
      if (failure) std::rethrow_exception(failure);
    for (std::size_t k = 0; k < outcomes.size(); ++k) {
      CalibrationOutcome& calibrated = outcomes[k];
      const CaseLabel& label = prepared.labels[first_case + k];
      if (calibrated.hinf_design) {
        nlohmann::json entry = design_entry(*calibrated.hinf_design, phi_gains[k],
                                            prepared.setups[first_case + k].scenario.measurement);
        entry["plant"] = label.plant;
        entry["scenario"] = label.scenario;
        entry["tuning"] = calibrated.record["hinf"]["chosen"];
        prepared.design.push_back(entry);
      }
      calibrations.push_back({{"calibration", calibrated.record}});
    }
  }
  for (nlohmann::json& calibration : calibrations) prepared.design.push_back(calibration);
}

}  // namespace

PreparedCases prepare_cases(const Config& config, std::int64_t sweep_point, DesignCache* cache,
                            int threads) {
  PreparedCases prepared;
  try {
    design_cases(config, sweep_point, prepared, cache, threads);
  } catch (const SynthesisFailure& failure) {
    // A plain campaign without certified gains does not run (exit 3). A sweep point without
    // them is kept: its cases are stored as failed trials with the reason, so the curves show
    // where the certificate ends instead of silently losing the point.
    if (sweep_point == CaseLabel{}.sweep_point) throw;
    prepared = PreparedCases{};
    prepared.infeasible = failure.what();
    const DesignedObserver no_gains = vertices_only(config);
    for (PlantKind plant : config.campaign.plants)
      for (const std::string& name : config.campaign.scenarios)
        for (Measurement measurement : config.campaign_measurements()) {
          prepared.setups.push_back(make_trial_setup(config, find_scenario(name, config.scenarios),
                                                     plant, no_gains, measurement));
          prepared.labels.push_back({to_string(plant), name, to_string(measurement), sweep_point});
        }
    prepared.design.push_back({{"infeasible", prepared.infeasible}});
  }
  if (sweep_point != CaseLabel{}.sweep_point)
    for (nlohmann::json& entry : prepared.design) entry["sweep_point"] = sweep_point;
  return prepared;
}

void RunOptions::validate() const {
  if (out_dir.empty()) throw InvalidSetting("out", "", "a directory path");
  if (threads < 0 || threads > 1024)
    throw InvalidSetting("threads", std::to_string(threads), "0 (all cores) to 1024");
  if (shard.count < 1 || shard.count > kMaxTrials || shard.index < 0 || shard.index >= shard.count)
    throw InvalidSetting("shard", std::to_string(shard.index) + "/" + std::to_string(shard.count),
                         "i/N with 0 <= i < N");
}

namespace {

/// Validates `options` and `config` for trials, and returns every sweep point's
/// configuration, each validated for trials too (an error names its point): a sweep point
/// may move what trials need (a scenario's dt, the operating points).
std::vector<Config> validated_point_configs(const Config& config, const RunOptions& options) {
  options.validate();
  config.validate();
  config.validate_for_trials();
  std::vector<Config> point_configs;
  for (std::int64_t point = 0; point < config.sweep.points(); ++point) {
    point_configs.push_back(sweep_point_config(config, point));
    try {
      point_configs.back().validate_for_trials();
    } catch (const InvalidSetting& e) {
      throw InvalidSetting(e.field + " at sweep point " + std::to_string(point), e.value,
                           e.expected);
    }
  }
  return point_configs;
}

/// The campaign row of this shard (started now).
CampaignRecord campaign_record(const Config& config, const Shard& shard) {
  const CampaignSettings& campaign = config.campaign;
  CampaignRecord record;
  record.name = campaign.name;
  record.seed = campaign.seed;
  record.trials = campaign.trials;
  record.shard_index = shard.index;
  record.shard_count = shard.count;
  std::tie(record.first_trial, record.end_trial) = shard_range(campaign.trials, shard);
  record.config_json = to_json(config).dump();
  record.config_source = config.source;
  record.config_text = config.text;
  record.version = kVersion;
  record.started_at = utc_now();
  return record;
}

/// What rank 0 finds in (on --resume) or makes of the output directory before any work.
/// Other ranks hold nothing.
struct OutputDirectory {
  std::unique_ptr<ResultStore> store;  ///< a resumed campaign's; a new one's comes later
  TrialRanges done;                    ///< trial indices already stored (resume)
  bool finished = false;               ///< the resumed campaign was marked finished
  std::shared_ptr<CampaignLock> lock;  ///< rank 0 is the one writer of the directory
  bool created = false;                ///< this run created the directory
};

/// Rank 0 reopens the store (--resume) or prepares a new directory, and takes its lock.
/// When rank 0 rejects the input, every rank throws (no rank left waiting).
OutputDirectory open_output_directory(const RunOptions& options, const CampaignRecord& record,
                                      const MpiContext& mpi) {
  OutputDirectory directory;
  std::exception_ptr rejected;
  if (mpi.rank() == 0) {
    try {
      if (options.resume) {
        // Locked only where a campaign is, and a lock file this refused resume created is
        // removed again: a refused resume writes nothing.
        std::error_code error;
        const std::filesystem::path lock_file =
            std::filesystem::path(options.out_dir) / kCampaignLockFile;
        const bool had_lock_file = std::filesystem::exists(lock_file, error);
        if (std::filesystem::exists(results_database_path(options.out_dir), error))
          directory.lock = std::make_shared<CampaignLock>(options.out_dir, "--out");
        ResumedStore resumed;
        try {
          resumed = resume_campaign_store(options.out_dir, record);
        } catch (...) {
          directory.lock.reset();
          if (!had_lock_file) std::filesystem::remove(lock_file, error);
          throw;
        }
        directory.store = std::move(resumed.store);
        directory.done = std::move(resumed.done);
        directory.finished = resumed.finished;
      } else {
        std::error_code error;
        directory.created = !std::filesystem::exists(options.out_dir, error) && !error;
        prepare_output_directory(options.out_dir);
        directory.lock = std::make_shared<CampaignLock>(options.out_dir, "--out");
      }
    } catch (...) {
      rejected = std::current_exception();
    }
  }
  if (!mpi.all(rejected == nullptr)) {
    if (rejected) std::rethrow_exception(rejected);
    throw InputError("rank " + std::to_string(mpi.rank()) + ": rank 0 rejected the input");
  }
  return directory;
}

/// The campaign's cases in the engine's order: one configuration's, or every sweep point's.
struct CampaignCases {
  std::vector<TrialSetup> setups;
  std::vector<CaseLabel> labels;                    ///< labels[i] names setups[i]
  std::vector<std::string> infeasible;              ///< per case: why its sweep point has no design
  nlohmann::json design = nlohmann::json::array();  ///< the stored design list

  void add(PreparedCases prepared) {
    for (std::size_t i = 0; i < prepared.setups.size(); ++i) {
      // nlpv trials run kLaneWidth to a call, in SIMD lanes (sim/batch.hpp).
      CaseLabel label = prepared.labels[i];
      if (prepared.setups[i].plant == PlantKind::Nlpv) label.batch_width = sim::kLaneWidth;
      setups.push_back(std::move(prepared.setups[i]));
      labels.push_back(std::move(label));
      infeasible.push_back(prepared.infeasible);
    }
    for (nlohmann::json& entry : prepared.design) design.push_back(std::move(entry));
  }
};

/// Designs, calibrates and sets up every case. A design that fails (exit 3) leaves no
/// empty output directory behind: the one this run created is removed with its lock.
CampaignCases prepare_campaign_cases(const Config& config, const std::vector<Config>& point_configs,
                                     const RunOptions& options, bool root,
                                     OutputDirectory& directory) {
  CampaignCases cases;
  DesignCache design_cache;  // the sweep points' designs, by what they depend on
  try {
    if (config.sweep.active())
      for (std::int64_t point = 0; point < config.sweep.points(); ++point)
        cases.add(prepare_cases(point_configs[static_cast<std::size_t>(point)], point,
                                &design_cache, options.threads));
    else
      cases.add(prepare_cases(config, CaseLabel{}.sweep_point, nullptr, options.threads));
  } catch (...) {
    if (root && directory.created) {
      directory.lock.reset();
      std::error_code error;
      std::filesystem::remove(std::filesystem::path(options.out_dir) / kCampaignLockFile, error);
      std::filesystem::remove(options.out_dir, error);  // only if empty
    }
    throw;
  }
  return cases;
}

/// Trial-case records one block holds at most. A block's records are in memory together
/// (about 400 bytes each, and the block writer queues up to two blocks besides the one it
/// writes and the one being run), so the cap is on records, not on the configured trial
/// count, which multiplies with the sweep points, cases and estimators: a 1000-point sweep
/// with block_size = 100000 would otherwise hold 10⁸ records (tens of GB).
constexpr std::int64_t kMaxRecordsPerBlock = std::int64_t{1} << 16;

/// The trial indices per block: the configured block_size, fewer when its records would
/// exceed kMaxRecordsPerBlock. Only the commit granularity changes, never a result.
std::int64_t block_trials(std::int64_t block_size, std::size_t cases) {
  const std::int64_t by_memory =
      std::max<std::int64_t>(1, kMaxRecordsPerBlock / std::max<std::int64_t>(1, cases));
  return std::min(block_size, by_memory);
}

/// The blocks of this shard that are still to run. Every rank needs the same plan: rank 0,
/// which alone read what is done, sends it.
BlockPlan plan_pending_blocks(const CampaignRecord& record, const TrialRanges& done,
                              std::int64_t block_size, const MpiContext& mpi) {
  const bool root = mpi.rank() == 0;
  TrialRanges todo = pending_trials(record.first_trial, record.end_trial, done);
  if (mpi.active()) {
    std::vector<std::uint8_t> bytes;
    if (root) bytes = nlohmann::json::to_cbor(nlohmann::json(todo.ranges()));
    if (root)
      for (int r = 1; r < mpi.size(); ++r) mpi.send(r, 0, bytes);
    if (!root) {
      todo = TrialRanges{};
      for (const auto& [first, end] :
           nlohmann::json::from_cbor(mpi.receive(0, 0))
               .get<std::vector<std::pair<std::int64_t, std::int64_t>>>())
        todo.append(first, end);
    }
  }
  return BlockPlan(std::move(todo), block_size);
}

/// Trial 0 is the campaign's representative trial: its series is stored for reports, at
/// most kMaxStoredSeriesSamples of it (every k-th sample and the last), so a long
/// scenario's record stays small (10⁶ samples held 320 MB). It runs alone, with its sink;
/// alone or in a batch, its numbers are the same bits.
void run_representative_trial(const TrialSetup& setup, std::uint64_t seed,
                              TrialWorkspace& workspace, TrialRecord& r) {
  const std::int64_t steps = setup.scenario.steps();
  // ⌊steps/stride⌋ + 1 kept, plus the last when stride does not divide steps: at most
  // kMaxStoredSeriesSamples with stride = ⌈steps / (kMax − 1)⌉.
  const std::int64_t stride = std::max<std::int64_t>(
      1, (steps + kMaxStoredSeriesSamples - 2) / (kMaxStoredSeriesSamples - 1));
  const SampleSink sink = [&r, stride, steps, k = std::int64_t{0}](const Sample& s) mutable {
    if (k % stride == 0 || k == steps) r.series.push_back(series_row(s));
    ++k;
  };
  try {
    r.result = run_trial(setup, seed, 0, workspace, sink);
  } catch (const PlantLeftEnvelope& error) {
    r.failed = true;
    r.reason = error.what();
    r.series.clear();
  }
}

/// The engine's trial function: the items (one case's) into their records, on the thread's
/// workspace (built on first use, dropped after a multibody failure).
void run_case_trials(const CampaignCases& cases, const Config& config,
                     std::unique_ptr<TrialWorkspace>& workspace,
                     const std::vector<TrialItem>& items,
                     const std::vector<TrialRecord*>& records) {
  const std::size_t case_index = items.front().case_index;
  if (!cases.infeasible[case_index].empty()) {
    for (TrialRecord* r : records) {
      r->failed = true;
      r->reason = "no certified design at this sweep point: " + cases.infeasible[case_index];
    }
    return;
  }
  if (!workspace)
    workspace = std::make_unique<TrialWorkspace>(TrialWorkspace{sim::Arm(config.arm)});
  const TrialSetup& setup = cases.setups[case_index];
  const std::uint64_t seed = config.campaign.seed;
  std::vector<std::uint64_t> batch;
  std::vector<TrialRecord*> batch_records;
  for (std::size_t i = 0; i < items.size(); ++i) {
    TrialRecord& r = *records[i];
    if (r.trial != 0) {
      batch.push_back(static_cast<std::uint64_t>(items[i].trial));
      batch_records.push_back(&r);
      continue;
    }
    run_representative_trial(setup, seed, *workspace, r);
  }
  // A failed multibody trial may leave Simbody mid-step: the thread rebuilds its arm, as
  // after any failure (the engine's on_trial_failure).
  const auto after = [&] {
    for (TrialRecord* r : records)
      if (r->failed && setup.plant == PlantKind::Multibody) workspace.reset();
  };
  if (batch.empty()) return after();
  std::vector<BatchTrial> trials = run_trial_batch(setup, seed, batch, *workspace);
  for (std::size_t i = 0; i < trials.size(); ++i) {
    TrialRecord& r = *batch_records[i];
    if (trials[i].failed()) {
      r.failed = true;
      r.reason = trials[i].plant_failure;
    } else {
      r.result = std::move(trials[i].result);
    }
  }
  after();
}

/// Counts the trial indices committed (each block holds every case's records of its
/// indices) and reports them to options.on_progress; called on the engine's writer thread.
class ProgressCounter {
 public:
  ProgressCounter(const RunOptions& options, std::int64_t total, std::int64_t done_at_start,
                  std::size_t case_count)
      : on_progress_(options.on_progress),
        total_(total),
        done_at_start_(done_at_start),
        case_count_(std::max<std::size_t>(1, case_count)),
        committed_(done_at_start) {}
  void block_committed(const std::vector<TrialRecord>& block) {
    committed_ += static_cast<std::int64_t>(block.size() / case_count_);
    if (on_progress_)
      on_progress_(
          {committed_, total_, done_at_start_,
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()});
  }
  std::int64_t committed() const { return committed_; }

 private:
  const std::function<void(const CampaignProgress&)>& on_progress_;
  const std::int64_t total_, done_at_start_;
  const std::size_t case_count_;
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::int64_t committed_;
};

/// The run's summary from the engine's; a storage error is a StorageFailure, and rank 0
/// marks a campaign that ran to its end finished.
CampaignRunSummary summarize_run(EngineSummary engine, std::int64_t committed,
                                 std::shared_ptr<CampaignLock> lock, ResultStore* store,
                                 const std::string& db_path) {
  CampaignRunSummary summary;
  summary.lock = std::move(lock);
  summary.engine = std::move(engine);
  summary.trials_committed = committed;
  if (!summary.engine.storage_error.empty())
    throw StorageFailure(db_path + ": cannot commit trials (" + summary.engine.storage_error +
                         "); " + std::to_string(committed) +
                         " trials committed before are intact; fix the cause and resume the "
                         "campaign");
  summary.outcome = summary.engine.interrupted ? RunOutcome::Interrupted : RunOutcome::Completed;
  if (store && summary.engine.interrupted) {
    // The summary that follows an interruption reads per cell too: without the indexes
    // every cell query would scan the table (a 1000-point sweep stopped mid-way took minutes).
    try {
      store->build_indexes();
    } catch (const std::exception&) {
      // Only slower: the summary reads the same rows without them.
    }
  }
  if (store && !summary.engine.interrupted) {
    try {
      store->set_finished(utc_now());
    } catch (const std::exception& error) {
      throw StorageFailure(db_path + ": cannot mark the campaign finished (" + error.what() +
                           "); all trials are committed; resume the campaign to finish it");
    }
  }
  return summary;
}

}  // namespace

CampaignRunSummary run_campaign(const Config& config, const RunOptions& options) {
  const MpiContext& mpi = MpiContext::instance();
  const bool root = mpi.rank() == 0;

  // Validate everything before any work or any write.
  const std::vector<Config> point_configs = validated_point_configs(config, options);
  const CampaignRecord record = campaign_record(config, options.shard);
  OutputDirectory directory = open_output_directory(options, record, mpi);
  // Resuming a finished campaign has nothing to run: no design, no write, finished_at kept.
  if (!mpi.all(!directory.finished)) {
    CampaignRunSummary summary;
    summary.trials_committed = directory.done.count();
    summary.lock = directory.lock;
    return summary;
  }

  // A new campaign's database is created only once its cases are designed: bad input or an
  // infeasible design leaves nothing behind.
  const CampaignCases cases =
      prepare_campaign_cases(config, point_configs, options, root, directory);
  if (root && !directory.store) directory.store = create_campaign_store(options.out_dir, record);
  if (root) directory.store->set_design(cases.design.dump());
  const BlockPlan plan = plan_pending_blocks(
      record, directory.done, block_trials(config.campaign.block_size, cases.labels.size()), mpi);

  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  std::vector<std::unique_ptr<TrialWorkspace>> workspaces(static_cast<std::size_t>(threads));
  const BatchTrialFunction trial = [&](const std::vector<TrialItem>& items, int thread,
                                       const std::vector<TrialRecord*>& records) {
    run_case_trials(cases, config, workspaces[static_cast<std::size_t>(thread)], items, records);
  };
  ProgressCounter progress(options, record.end_trial - record.first_trial, directory.done.count(),
                           cases.labels.size());
  EngineOptions engine_options;
  engine_options.threads = threads;
  // A failed trial may leave Simbody mid-step: that thread rebuilds its arm.
  engine_options.on_trial_failure = [&](int thread) {
    workspaces[static_cast<std::size_t>(thread)].reset();
  };
  engine_options.on_block_committed = [&](const std::vector<TrialRecord>& block) {
    progress.block_committed(block);
  };
  engine_options.stop_requested = [] { return g_interrupted.load() != 0; };

  InterruptGuard interrupt_guard;
  StoreSink sink(directory.store.get());
  EngineSummary engine = run_trials(plan, cases.labels, trial, sink, engine_options, mpi);
  return summarize_run(std::move(engine), progress.committed(), directory.lock,
                       root ? directory.store.get() : nullptr,
                       results_database_path(options.out_dir));
}

}  // namespace hinfmc::study
