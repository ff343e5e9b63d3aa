#include "study/campaign_runner.hpp"

#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "study/design.hpp"
#include "study/errors.hpp"
#include "study/mpi_context.hpp"
#include "study/result_reader.hpp"
#include "study/result_store.hpp"
#include "study/version.hpp"
#include "synthesis/json.hpp"

namespace hinfmc::study {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) {
  g_interrupted = 1;
}

/// Restores the previous SIGINT/SIGTERM handlers on scope exit.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = 0;
    previous_int_ = std::signal(SIGINT, on_interrupt);
    previous_term_ = std::signal(SIGTERM, on_interrupt);
  }
  ~InterruptGuard() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

struct Item {
  std::int64_t trial;
  std::size_t setup;  ///< index into the (plant, scenario) setups
};

// The MPI codec of a block: CBOR keeps every double bit for bit (float64), NaN included.
std::vector<std::uint8_t> serialize(const std::vector<TrialRecord>& records) {
  nlohmann::json j = nlohmann::json::array();
  for (const TrialRecord& r : records) {
    nlohmann::json outcomes = nlohmann::json::array();
    for (const EstimatorOutcome& o : r.result.outcomes) {
      nlohmann::json metrics = nlohmann::json::array();
      for (const auto& values : o.metrics.values) metrics.push_back(values);
      outcomes.push_back({{"estimator", static_cast<int>(o.estimator)},
                          {"metrics", metrics},
                          {"diverged", o.diverged},
                          {"diverged_at", o.diverged_at}});
    }
    j.push_back({{"trial", r.trial},
                 {"plant", r.plant},
                 {"scenario", r.scenario},
                 {"failed", r.failed},
                 {"reason", r.reason},
                 {"wall_seconds", r.wall_seconds},
                 {"payload", r.result.payload},
                 {"delta_a_norm", r.result.delta_a_norm},
                 {"l2_gain", r.result.l2_gain},
                 {"samples", r.result.samples},
                 {"outcomes", outcomes},
                 {"series", r.series}});
  }
  return nlohmann::json::to_cbor(j);
}

std::vector<TrialRecord> deserialize(const std::vector<std::uint8_t>& bytes) {
  const nlohmann::json j = nlohmann::json::from_cbor(bytes);
  std::vector<TrialRecord> records;
  for (const nlohmann::json& e : j) {
    TrialRecord r;
    r.trial = e["trial"];
    r.plant = e["plant"];
    r.scenario = e["scenario"];
    r.failed = e["failed"];
    r.reason = e["reason"];
    r.wall_seconds = e["wall_seconds"];
    r.result.payload = e["payload"];
    r.result.delta_a_norm = e["delta_a_norm"];
    r.result.l2_gain = e["l2_gain"];
    r.result.samples = e["samples"];
    for (const nlohmann::json& o : e["outcomes"]) {
      EstimatorOutcome outcome;
      outcome.estimator = static_cast<vocabulary::EstimatorId>(o["estimator"].get<int>());
      for (std::size_t m = 0; m < vocabulary::kMetricCount; ++m)
        outcome.metrics.values[m] = o["metrics"][m].get<std::array<double, sim::kStates>>();
      outcome.diverged = o["diverged"];
      outcome.diverged_at = o["diverged_at"];
      r.result.outcomes.push_back(outcome);
    }
    r.series = e["series"].get<std::vector<vocabulary::SeriesRow>>();
    records.push_back(std::move(r));
  }
  return records;
}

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

/// The live progress line on stderr: done/total, trials per second, ETA.
class Progress {
 public:
  Progress(std::int64_t total, std::int64_t already, bool enabled)
      : total_(total),
        done_(already),
        start_done_(already),
        enabled_(enabled),
        start_(std::chrono::steady_clock::now()) {}
  void advance(std::int64_t trials) {
    done_ += trials;
    if (!enabled_) return;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = seconds > 0 ? (done_ - start_done_) / seconds : 0;
    const double eta = rate > 0 ? (total_ - done_) / rate : 0;
    std::fprintf(stderr, "\r  %lld/%lld trials  %.1f trials/s  ETA %.0f s   ",
                 static_cast<long long>(done_), static_cast<long long>(total_), rate, eta);
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_) std::fprintf(stderr, "\n");
  }
  std::int64_t done() const { return done_; }

 private:
  std::int64_t total_, done_, start_done_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
};

/// Commits blocks on its own thread, in the order they were pushed; at most two blocks wait.
/// The store and the progress line are touched only by this thread until finish().
class BlockWriter {
 public:
  BlockWriter(ResultStore& store, Progress& progress, std::size_t items_per_trial)
      : store_(store),
        progress_(progress),
        items_per_trial_(std::max<std::size_t>(1, items_per_trial)),
        thread_([this] { loop(); }) {}
  ~BlockWriter() {
    if (thread_.joinable()) finish();
  }
  void push(std::vector<TrialRecord> records) {
    std::unique_lock<std::mutex> lock(mutex_);
    space_.wait(lock, [this] { return queue_.size() < 2 || !error_.empty(); });
    if (!error_.empty()) return;
    queue_.push_back(std::move(records));
    ready_.notify_one();
  }
  bool failed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return !error_.empty();
  }
  /// Commits what is queued, stops the thread, and returns the first error ("" when none).
  std::string finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
    }
    ready_.notify_one();
    thread_.join();
    return error_;
  }

 private:
  void loop() {
    for (;;) {
      std::vector<TrialRecord> records;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [this] { return !queue_.empty() || closing_; });
        if (queue_.empty()) return;
        records = std::move(queue_.front());
        queue_.pop_front();
      }
      try {
        store_.write_block(records);
        progress_.advance(static_cast<std::int64_t>(records.size() / items_per_trial_));
      } catch (const std::exception& error) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = error.what();
        queue_.clear();
        space_.notify_all();
        return;
      }
      space_.notify_all();
    }
  }

  ResultStore& store_;
  Progress& progress_;
  std::size_t items_per_trial_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<std::vector<TrialRecord>> queue_;
  bool closing_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  Shard shard;
  try {
    std::size_t used_i = 0, used_n = 0;
    if (slash == std::string::npos || slash == 0 || text[0] == '-' || text[slash + 1] == '-')
      throw std::invalid_argument(text);
    shard.index = std::stoll(text.substr(0, slash), &used_i);
    shard.count = std::stoll(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw InputError("--shard '" + text + "': expected i/N with integers 0 <= i < N");
  }
  if (shard.count < 1 || shard.count > kMaxTrials || shard.index < 0 || shard.index >= shard.count)
    throw InputError("--shard '" + text + "': expected i/N with integers 0 <= i < N");
  return shard;
}

std::pair<std::int64_t, std::int64_t> shard_range(std::int64_t trials, const Shard& shard) {
  // i·T <= N·T <= 10⁸·10⁸ fits in 64 bits (both are capped at kMaxTrials), so ⌊iT/N⌋ is exact.
  const auto bound = [&](std::int64_t i) { return i * trials / shard.count; };
  return {bound(shard.index), bound(shard.index + 1)};
}

RunOutcome run_campaign(const Config& config, const RunOptions& options) {
  const MpiContext& mpi = MpiContext::instance();
  const CampaignSettings& campaign = config.campaign;
  const fs::path dir(options.out_dir);
  const std::string db_path = results_database_path(options.out_dir);
  const bool root = mpi.rank() == 0;

  // --- Validate everything before any work or any write -------------------------------
  if (options.out_dir.empty()) throw InputError("--out: expected a directory path");
  if (options.threads < 0 || options.threads > 1024)
    throw InputError("--threads " + std::to_string(options.threads) + ": expected 1..1024");
  std::vector<Scenario> scenarios;
  for (const std::string& name : campaign.scenarios) {
    Scenario scenario = find_scenario(name, config.scenarios);
    scenario.burn_in = campaign.burn_in;
    scenarios.push_back(scenario);
  }
  CampaignRecord record;
  record.name = campaign.name;
  record.seed = campaign.seed;
  record.trials = campaign.trials;
  record.shard_index = options.shard.index;
  record.shard_count = options.shard.count;
  std::tie(record.first_trial, record.end_trial) = shard_range(campaign.trials, options.shard);
  record.config_json = to_json(config).dump();
  record.config_source = config.source;
  record.config_text = config.text;
  record.version = kVersion;
  record.started_at = utc_now();

  std::unique_ptr<ResultStore> store;
  std::set<std::int64_t> done;
  std::exception_ptr rejected;
  if (root) {
    try {
      if (!options.resume) {
        std::error_code error;
        fs::create_directories(dir, error);
        if (error || !fs::is_directory(dir))
          throw InputError("--out " + options.out_dir + ": cannot create the directory" +
                           (error ? " (" + error.message() + ")" : ""));
        if (::access(dir.c_str(), W_OK) != 0)
          throw InputError("--out " + options.out_dir + ": the directory is not writable");
        if (fs::exists(db_path))
          throw InputError(db_path +
                           ": already exists; use --resume to continue it or another --out");
      }
      if (options.resume) {
        if (!fs::exists(db_path))
          throw InputError("--resume: " + db_path + " does not exist; nothing to resume");
        store = std::make_unique<ResultStore>(ResultStore::open_existing(db_path));
        const CampaignRecord stored = ResultReader(store->database()).campaign();
        if (stored.config_json != record.config_json)
          throw InputError("--resume: " + db_path +
                           " was run with a different configuration (compare its campaign."
                           "config_json with this run's settings); refusing to mix results");
        if (stored.shard_index != record.shard_index || stored.shard_count != record.shard_count)
          throw InputError("--resume: " + db_path + " holds shard " +
                           std::to_string(stored.shard_index) + "/" +
                           std::to_string(stored.shard_count) + ", not the requested one");
        done = ResultReader(store->database()).completed_trials();
      }
    } catch (...) {
      rejected = std::current_exception();
    }
  }
  // Every rank stops together when rank 0 rejects the input (no rank left waiting).
  if (!mpi.all(rejected == nullptr)) {
    if (rejected) std::rethrow_exception(rejected);
    throw InputError("rank " + std::to_string(mpi.rank()) + ": rank 0 rejected the input");
  }

  // --- Design once per distinct Φ gain (Ipopt runs serialized inside) --------------------
  std::map<double, DesignedObserver> designs;
  for (const Scenario& scenario : scenarios)
    if (!designs.count(scenario.phi_gain))
      designs.emplace(scenario.phi_gain,
                      design_observer(config, config.synthesis.measurement, scenario.phi_gain));
  std::vector<TrialSetup> setups;
  std::vector<std::pair<std::string, std::string>> labels;
  for (PlantKind plant : campaign.plants)
    for (const Scenario& scenario : scenarios) {
      setups.push_back(make_trial_setup(config, scenario, plant, designs.at(scenario.phi_gain)));
      labels.emplace_back(to_string(plant), scenario.name);
    }

  if (root && !store) {
    store = std::make_unique<ResultStore>(ResultStore::create(db_path, record));
  }
  if (root) {
    nlohmann::json design = nlohmann::json::array();
    for (const auto& [phi_gain, observer] : designs) {
      nlohmann::json entry = synthesis::to_json(observer.result);
      entry["phi_gain"] = phi_gain;
      design.push_back(entry);
    }
    store->set_design(design.dump());
  }

  // --- The blocks of this shard that are still to run ----------------------------------
  // Every rank needs the same block list: rank 0 broadcasts what is done by encoding it in
  // the list it computes (ranks other than 0 run only on fresh campaigns or read nothing).
  std::vector<std::int64_t> todo;
  for (std::int64_t t = record.first_trial; t < record.end_trial; ++t)
    if (!done.count(t)) todo.push_back(t);
  if (mpi.active()) {
    std::vector<std::uint8_t> bytes;
    if (root) bytes = nlohmann::json::to_cbor(nlohmann::json(todo));
    if (root)
      for (int r = 1; r < mpi.size(); ++r) mpi.send(r, 0, bytes);
    else
      todo = nlohmann::json::from_cbor(mpi.receive(0, 0)).get<std::vector<std::int64_t>>();
  }
  const std::int64_t block_size = campaign.block_size;
  const std::int64_t blocks =
      (static_cast<std::int64_t>(todo.size()) + block_size - 1) / block_size;

  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  std::vector<std::unique_ptr<TrialWorkspace>> workspaces(static_cast<std::size_t>(threads));
  InterruptGuard interrupt_guard;
  Progress progress(record.end_trial - record.first_trial, static_cast<std::int64_t>(done.size()),
                    root && !options.quiet && ::isatty(STDERR_FILENO));

  auto compute_block = [&](std::int64_t b) {
    const std::int64_t begin = b * block_size;
    const std::int64_t end = std::min<std::int64_t>(begin + block_size, todo.size());
    std::vector<Item> items;
    for (std::int64_t i = begin; i < end; ++i)
      for (std::size_t s = 0; s < setups.size(); ++s) items.push_back({todo[i], s});
    std::vector<TrialRecord> records(items.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (std::size_t k = 0; k < items.size(); ++k) {
      auto& workspace = workspaces[static_cast<std::size_t>(omp_get_thread_num())];
      TrialRecord& r = records[k];
      r.trial = items[k].trial;
      r.plant = labels[items[k].setup].first;
      r.scenario = labels[items[k].setup].second;
      const auto start = std::chrono::steady_clock::now();
      try {
        if (!workspace)
          workspace = std::make_unique<TrialWorkspace>(TrialWorkspace{sim::Arm(config.arm)});
        // Trial 0 is the campaign's representative trial: its series is stored for reports.
        SampleSink sink;
        if (r.trial == 0) sink = [&r](const Sample& s) { r.series.push_back(series_row(s)); };
        r.result = run_trial(setups[items[k].setup], campaign.seed,
                             static_cast<std::uint64_t>(r.trial), *workspace, sink);
      } catch (const std::exception& error) {
        r.failed = true;
        r.reason = error.what();
        r.series.clear();
        workspace.reset();  // a failed trial may leave Simbody mid-step: rebuild
      }
      r.wall_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return records;
  };

  // Rank 0 commits on a writer thread, so the OpenMP team computes block b + 1 while block b
  // is written (SQLite inserts are otherwise a serial share of every block).
  std::unique_ptr<BlockWriter> writer;
  if (root) writer = std::make_unique<BlockWriter>(*store, progress, setups.size());
  auto storage_failure = [&](const std::string& reason) {
    return StorageFailure(db_path + ": cannot commit trials (" + reason + "); " +
                          std::to_string(progress.done()) +
                          " trials committed before are intact; fix the cause and continue "
                          "with --resume");
  };
  bool interrupted = false;
  for (std::int64_t b = 0; b < blocks; ++b) {
    const int owner = static_cast<int>(b % mpi.size());
    if (owner != mpi.rank() && !root) continue;
    if (writer && writer->failed()) break;
    std::vector<TrialRecord> records;
    if (owner == mpi.rank())
      records = compute_block(b);
    else
      records = deserialize(mpi.receive(owner, static_cast<int>(b + 1)));
    if (!root) {
      mpi.send(0, static_cast<int>(b + 1), serialize(records));
      continue;
    }
    writer->push(std::move(records));
    if (g_interrupted && !mpi.active()) {
      interrupted = b + 1 < blocks;
      break;
    }
  }
  if (writer) {
    const std::string failure = writer->finish();
    if (!failure.empty()) {
      progress.finish();
      throw storage_failure(failure);
    }
  }
  progress.finish();
  if (root && !interrupted) {
    try {
      store->set_finished(utc_now());
    } catch (const std::exception& error) {
      throw StorageFailure(db_path + ": cannot mark the campaign finished (" + error.what() +
                           "); all trials are committed; run --resume to finish it");
    }
  }
  return interrupted ? RunOutcome::Interrupted : RunOutcome::Completed;
}

}  // namespace hinfmc::study
