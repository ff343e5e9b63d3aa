#include "hinfmc/model/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"

namespace hinfmc::study {

namespace {

using vocabulary::EstimatorId;

bool runs(const Config& config, EstimatorId id) {
  return config.campaign.runs(id);
}

/// How far a grid extends past one edge: steps beyond the initial grid, per axis and side. The
/// hard limits bind first on every axis today (q: 40 steps of √10 below 1e-10); this guards
/// an axis without a near one.
constexpr int kMaxExtensionSteps = 64;
/// Rounds of the search beyond the initial grid. Each round moves to a strictly better point
/// of a finite lattice, so the search ends anyway; the cap bounds its cost, and the record
/// says when it was reached.
constexpr int kMaxSearchRounds = 64;

/// Criteria within this relative distance are a tie, which goes to the candidate tried first.
/// A criterion from a few calibration trials has a Monte Carlo error of several per cent, so
/// a difference of 0.1 % decides nothing; where the criterion is flat (a q_j far below what
/// matters) a search that followed such differences would wander without learning anything.
constexpr double kTieTolerance = 1e-3;

/// Whether criterion `a` beats `b` by more than a tie.
bool lower(double a, double b) {
  return std::isinf(b) ? a < b : a < b - kTieTolerance * std::abs(b);
}

/// One candidate of one estimator: its settings in words and its running score.
struct Candidate {
  EstimatorId estimator = EstimatorId::Hinf;
  nlohmann::json settings;
  std::unique_ptr<EstimatorPlan> plan;       ///< Tuning::Candidates
  const DesignedObserver* design = nullptr;  ///< Tuning::Design: the calibrated observer
  std::unique_ptr<sim::BatchEstimator> instance;
  double criterion_sum = 0;
  bool diverged = false;
};

/// Every candidate of one calibration, and what was tried but is no candidate.
struct CandidateGrid {
  std::vector<Candidate> candidates;  ///< the plans' candidates first, then the H∞ designs
  /// The H∞ grid points without a certified design, each its settings and "reason".
  std::vector<nlohmann::json> infeasible;
  /// No LMI-certified H∞ design is certified contracting in current form: they compete anyway.
  bool current_form_fallback = false;
  /// Per estimator: the candidates of its initial grid, and those added beyond an edge.
  std::map<EstimatorId, std::int64_t> initial, extended;
};

/// The candidates of every estimator the campaign runs whose plan gives them (a tuned
/// filter: each q_d of the grid for each Q_d structure tried), in registry order.
std::vector<Candidate> plan_candidates(const Config& config, const TrialSetup& setup,
                                       CandidateGrid& grid) {
  std::vector<Candidate> candidates;
  const EstimatorCase estimator_case = setup.estimator_case();
  for (const EstimatorDescriptor& d : estimator_descriptors()) {
    if (!runs(config, d.id) || config.estimator_settings.at(d.id).tuning() != Tuning::Candidates)
      continue;
    for (TuningCandidate& tried : setup.plans.at(d.id).candidates(config.calibration)) {
      Candidate c;
      c.estimator = d.id;
      c.settings = std::move(tried.settings);
      c.plan = std::move(tried.plan);
      c.instance = c.plan->make_batch(estimator_case);
      candidates.push_back(std::move(c));
      ++grid.initial[d.id];
    }
  }
  return candidates;
}

/// The certified design of one (disk radius, α, noise weight) of the grid, or nothing.
using DesignLookup = std::function<const std::optional<DesignedObserver>&(
    double radius, double alpha, double weight)>;

/// The design at an (r, α, w) point as a candidate appended to `out`, or its reason in
/// `grid.infeasible`. A candidate must be certified twice: by its LMI, and as the discrete
/// observer that runs (its current-form error map a contraction for every ρ) — unless the
/// grid is in its current-form fallback (below).
void add_hinf_point(const nlohmann::json& point, const DesignedObserver* d, const TrialSetup& setup,
                    CandidateGrid& grid, std::vector<Candidate>& out) {
  if (!d) {
    nlohmann::json entry = point;
    entry["reason"] = "LMI infeasible or not certified";
    grid.infeasible.push_back(entry);
    return;
  }
  if (!grid.current_form_fallback && !(d->current_form_bound < 1)) {
    nlohmann::json entry = point;
    entry["reason"] = "current-form bound " + setting_text(d->current_form_bound) + " >= 1";
    grid.infeasible.push_back(entry);
    return;
  }
  TrialSetup with_gains = setup;
  with_gains.L1 = d->L1;
  with_gains.L2 = d->L2;
  Candidate candidate;
  candidate.estimator = EstimatorId::Hinf;
  candidate.settings = point;
  candidate.design = d;
  candidate.instance = make_estimator(with_gains, EstimatorId::Hinf);
  candidate.settings["gamma"] = d->gamma;
  if (grid.current_form_fallback) candidate.settings["current_form_bound"] = d->current_form_bound;
  out.push_back(std::move(candidate));
}

const DesignedObserver* design_at(const DesignLookup& design, const nlohmann::json& point) {
  const std::optional<DesignedObserver>& d =
      design(point.at("disk_radius").get<double>(), point.at("alpha").get<double>(),
             point.at("noise_weight").get<double>());
  return d ? &*d : nullptr;
}

/// The calibrated observer's candidates, one per certified (r, α, w) of [hinf]'s grids,
/// appended to `grid`; the rest go to its `infeasible` with the reason.
void add_hinf_candidates(const HinfSettings& h, const TrialSetup& setup, const DesignLookup& design,
                         CandidateGrid& grid) {
  std::vector<nlohmann::json> points;
  bool any_certified = false, any_contracting = false;
  for (double radius : h.disk_radii)
    for (double alpha : h.alphas)
      for (double weight : h.noise_weights) {
        points.push_back({{"disk_radius", radius}, {"alpha", alpha}, {"noise_weight", weight}});
        if (const DesignedObserver* d = design_at(design, points.back())) {
          any_certified = true;
          any_contracting = any_contracting || d->current_form_bound < 1;
        }
      }
  // When no LMI-certified candidate is also contracting in current form (the bound is
  // sufficient, not necessary: with angles only it exceeds 1 for the whole default grid),
  // the LMI-certified ones compete and the record says that none is certified in its
  // current form. Points beyond the grid follow the same rule.
  grid.current_form_fallback = any_certified && !any_contracting;
  const std::size_t before = grid.candidates.size();
  for (const nlohmann::json& point : points)
    add_hinf_point(point, design_at(design, point), setup, grid, grid.candidates);
  grid.initial[EstimatorId::Hinf] = static_cast<std::int64_t>(grid.candidates.size() - before);
}

/// One calibrated estimator's axes and every point tried on them (its candidates and, for
/// the observer, the points without a certified design).
struct Extension {
  Extension() = default;
  Extension(EstimatorId id, std::vector<TuningAxis> tuning_axes)
      : estimator(id), axes(std::move(tuning_axes)) {}
  EstimatorId estimator = EstimatorId::Hinf;
  std::vector<TuningAxis> axes;
  std::vector<nlohmann::json> points;
  std::set<std::string> keys;

  /// The axes' coordinates of a candidate's settings (and its Q shape, which is no axis).
  nlohmann::json point_of(const nlohmann::json& settings) const {
    nlohmann::json point = nlohmann::json::object();
    for (const TuningAxis& a : axes) point[a.name] = settings.at(a.name);
    if (settings.contains("shape")) point["shape"] = settings["shape"];
    return point;
  }
  bool add(const nlohmann::json& settings) {
    const nlohmann::json point = point_of(settings);
    if (!keys.insert(point.dump()).second) return false;
    points.push_back(point);
    return true;
  }
  /// The values of `axis` among the tried points that agree with `at` everywhere else.
  std::vector<double> slice(const TuningAxis& axis, const nlohmann::json& at) const {
    std::vector<double> values;
    for (const nlohmann::json& p : points) {
      bool same = true;
      for (const auto& [key, value] : p.items())
        same &= key == axis.name || at.value(key, value) == value;
      if (same) values.push_back(p.at(axis.name).get<double>());
    }
    return values;
  }
};

/// The estimator's best candidate so far (smallest criterion, never diverged), or nullptr.
const Candidate* best_candidate(const std::vector<Candidate>& candidates, EstimatorId estimator) {
  const Candidate* best = nullptr;
  for (const Candidate& c : candidates)
    if (c.estimator == estimator && !c.diverged &&
        (!best || lower(c.criterion_sum, best->criterion_sum)))
      best = &c;
  return best;
}

/// One edge of what was tried that a candidate sits on: along `axis`, at its top (`up`) or
/// bottom, with the candidate's point.
struct Edge {
  const TuningAxis* axis;
  bool up;
  double value;
};

/// Every edge `best` sits on, axis by axis with the other coordinates as `best` has them (a
/// one-value axis is a fixed setting, not a search, and has none).
std::vector<Edge> edges_of(const Extension& e, const nlohmann::json& at) {
  std::vector<Edge> edges;
  for (const TuningAxis& axis : e.axes) {
    if (axis.values.size() < 2) continue;
    const double value = at.at(axis.name).get<double>();
    const std::vector<double> slice = e.slice(axis, at);
    const auto [low, high] = std::minmax_element(slice.begin(), slice.end());
    if (value == *high) edges.push_back({&axis, true, value});
    if (value == *low) edges.push_back({&axis, false, value});
  }
  return edges;
}

/// The points to try next around `best`, axis by axis with the other coordinates as `best`
/// has them, on each axis's lattice (TuningAxis::index_of):
///   beyond an edge of what was tried on that line, a step twice the distance to the nearest
///   tried value on the other side (one step from a lone point), so that a long walk costs
///   logarithmically many rounds;
///   toward a tried value more than one step away, halfway to it, so that in the end `best`'s
///   one-step neighbours on every axis have been tried (a lattice minimum);
/// never past a hard limit (a step that would is cut to it) or kMaxExtensionSteps beyond the
/// initial grid.
std::vector<nlohmann::json> next_points(Extension& e, const Candidate& best) {
  std::vector<nlohmann::json> out;
  const nlohmann::json at = e.point_of(best.settings);
  for (const TuningAxis& axis : e.axes) {
    if (axis.values.size() < 2) continue;  // a fixed setting, not a search
    const double value = at.at(axis.name).get<double>();
    const int i = axis.index_of(value);
    std::optional<int> below, above;
    for (double v : e.slice(axis, at)) {
      const int j = axis.index_of(v);
      if (j < i && (!below || j > *below)) below = j;
      if (j > i && (!above || j < *above)) above = j;
    }
    for (const bool up : {true, false}) {
      const std::optional<int> near = up ? above : below, far = up ? below : above;
      int step;
      if (!near)
        step = far ? 2 * std::abs(i - *far) : 1;
      else if (std::abs(*near - i) > 1)
        step = std::abs(*near - i) / 2;
      else
        continue;
      const int n = static_cast<int>(axis.values.size());
      int target = up ? i + step : i - step;
      target =
          up ? std::min(target, n - 1 + kMaxExtensionSteps) : std::max(target, -kMaxExtensionSteps);
      const double next = axis.value_at(target);
      if (next == value) continue;  // at the hard limit, or at the step limit
      nlohmann::json point = at;
      point[axis.name] = next;
      if (e.keys.count(point.dump())) continue;
      out.push_back(point);
    }
  }
  return out;
}

/// Where `best` still sits on an edge of what was tried, and why calibration stopped there:
/// a hard limit of the axis, the step limit, or the round limit.
nlohmann::json grid_edges(const Extension& e, const Candidate& best) {
  nlohmann::json edges = nlohmann::json::array();
  for (const Edge& edge : edges_of(e, e.point_of(best.settings))) {
    const std::optional<double> next = edge.axis->beyond(edge.value, edge.up);
    const std::string why =
        !next ? "hard limit"
        : edge.axis->steps_beyond(*next, edge.up) > kMaxExtensionSteps
            ? "step limit (" + std::to_string(kMaxExtensionSteps) + " steps beyond the grid)"
            : "round limit (" + std::to_string(kMaxSearchRounds) + " rounds)";
    edges.push_back({{"axis", edge.axis->name},
                     {"side", edge.up ? "high" : "low"},
                     {"value", edge.value},
                     {"why", why}});
  }
  return edges;
}

/// The weight of each state's mean squared error in the calibration criterion (w_j = 1, or
/// 1/s_j² with the case's state scales for the normalized criterion).
sim::State criterion_weights(const CalibrationSettings& settings, const TrialSetup& setup) {
  if (settings.criterion == CalibrationCriterion::Sum) return sim::State::Ones();
  const sim::State scales = state_scales(setup.metrics, output_matrix(setup.scenario.measurement),
                                         setup.scenario.measurement_noise);
  return scales.cwiseProduct(scales).cwiseInverse();
}

/// Runs every candidate on the same calibration trials (the criterion window from `from`),
/// adding each trial's criterion to its criterion_sum or marking it diverged. Returns the
/// number of trials skipped because the plant left its envelope; InputError when that is
/// every one.
/// `weights` are the criterion's (criterion_weights()); `recordings` holds each batch's plant
/// states: recorded on the first call, replayed after.
std::int64_t run_calibration_trials(const Config& config, const TrialSetup& setup,
                                    const sim::State& weights, std::vector<Candidate>& candidates,
                                    std::vector<PlantRecording>& recordings) {
  const CalibrationSettings& settings = config.calibration;
  TrialSetup calibration_setup = setup;
  calibration_setup.metrics.steady_from = settings.from;
  calibration_setup.uncertainty = config.tuning_uncertainty(setup.scenario);
  calibration_setup.noise = config.tuning_noise(setup.scenario);
  std::vector<std::unique_ptr<sim::BatchEstimator>> instances;
  for (Candidate& c : candidates) instances.push_back(std::move(c.instance));
  TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
  // A calibration trial whose plant leaves its envelope tells nothing of the candidates: it
  // is skipped for all of them alike (counted in the record).
  std::int64_t plant_failures = 0;
  std::string plant_failure;
  // nlpv calibration trials run sim::kLaneWidth to a batch (a multibody trial alone); the
  // results are taken in trial order, so the criteria's sums are those of one at a time.
  const std::int64_t batch_size = setup.plant == PlantKind::Nlpv ? sim::kLaneWidth : 1;
  std::vector<BatchTrial> batch;
  for (std::int64_t i = 0; i < settings.trials; ++i) {
    if (i % batch_size == 0) {
      std::vector<std::uint64_t> indices;
      for (std::int64_t j = i; j < std::min(settings.trials, i + batch_size); ++j)
        indices.push_back(kCalibrationFirstIndex + static_cast<std::uint64_t>(j));
      const auto batch_index = static_cast<std::size_t>(i / batch_size);
      if (recordings.size() <= batch_index) recordings.resize(batch_index + 1);
      batch = run_trials_with(calibration_setup, config.campaign.seed, indices, workspace,
                              instances, &recordings[batch_index]);
    }
    const BatchTrial& trial = batch[static_cast<std::size_t>(i % batch_size)];
    if (trial.failed()) {
      ++plant_failures;
      plant_failure = trial.plant_failure;
      // A failed multibody trial may leave Simbody mid-step: rebuild the arm.
      workspace = TrialWorkspace{sim::Arm(setup.nominal_arm)};
      continue;
    }
    const TrialResult& result = trial.result;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const EstimatorOutcome& outcome = result.outcomes[c];
      if (outcome.diverged) {
        candidates[c].diverged = true;
        continue;
      }
      const auto& rmse = outcome.metrics[vocabulary::MetricId::SteadyRmse];
      for (int j = 0; j < sim::kStates; ++j)
        candidates[c].criterion_sum +=
            weights[j] * rmse[static_cast<std::size_t>(j)] * rmse[static_cast<std::size_t>(j)];
    }
  }
  if (plant_failures == settings.trials)
    throw InputError("calibration for " + to_string(setup.plant) + " " + setup.scenario.name +
                     ": the plant leaves its envelope in every calibration trial (" +
                     plant_failure + ")");
  return plant_failures;
}

/// One estimator's candidates as the record lists them, and the one with the smallest
/// criterion among those that never diverged (nullptr: none).
struct Choice {
  nlohmann::json tried = nlohmann::json::array();
  const Candidate* best = nullptr;
  double best_criterion = std::numeric_limits<double>::infinity();
};

/// `by_design`: the estimator's candidates are designs (the grid's infeasible points count).
Choice choose(EstimatorId estimator, bool by_design, const CandidateGrid& grid,
              std::int64_t used_trials) {
  Choice choice;
  for (const Candidate& c : grid.candidates) {
    if (c.estimator != estimator) continue;
    const double criterion = c.diverged ? std::numeric_limits<double>::quiet_NaN()
                                        : c.criterion_sum / static_cast<double>(used_trials);
    nlohmann::json entry = c.settings;
    entry["criterion"] = c.diverged ? nlohmann::json(nullptr) : nlohmann::json(criterion);
    entry["diverged"] = c.diverged;
    choice.tried.push_back(entry);
    if (!c.diverged && lower(criterion, choice.best_criterion)) {
      choice.best_criterion = criterion;
      choice.best = &c;
    }
  }
  if (by_design)
    for (const nlohmann::json& entry : grid.infeasible) {
      nlohmann::json e = entry;
      e["certified"] = false;
      choice.tried.push_back(e);
    }
  return choice;
}

/// Gives `setup` each calibrated estimator's winner (the filters their q_d and Q_d shape,
/// the observer its gains) and records what was tried, scored and chosen.
CalibrationOutcome choose_and_record(const CalibrationSettings& settings, TrialSetup& setup,
                                     const sim::State& weights, const CandidateGrid& grid,
                                     const std::map<EstimatorId, Extension>& extensions,
                                     std::int64_t plant_failures) {
  nlohmann::json record = {
      {"plant", to_string(setup.plant)},
      {"scenario", setup.scenario.name},
      {"measurement", to_string(setup.scenario.measurement)},
      {"trials", settings.trials},
      {"from", settings.from},
      {"first_trial_index", kCalibrationFirstIndex},
      {"criterion", kCalibrationCriterionNames.name(settings.criterion)},
      {"weights", std::vector<double>(weights.data(), weights.data() + weights.size())},
      {"rule",
       "smallest mean over calibration trials of sum_j w_j mean_{t >= from} "
       "(x_j - xhat_j)^2; candidates that diverge in any trial are out; "
       "criteria within 0.1 % tie and go to the candidate tried first; "
       "while the best sits on an edge of what was tried along an axis, "
       "or has an untried one-step neighbour, further points are tried "
       "(doubling steps outward, halving inward) until it is a lattice "
       "minimum or at a hard limit"}};
  if (plant_failures > 0) record["plant_failures"] = plant_failures;
  const std::int64_t used_trials = settings.trials - plant_failures;
  CalibrationOutcome outcome;
  for (const EstimatorDescriptor& d : estimator_descriptors()) {
    const EstimatorId estimator = d.id;
    const bool by_design = estimator == EstimatorId::Hinf;
    const Choice choice = choose(estimator, by_design, grid, used_trials);
    if (choice.tried.empty()) continue;
    const std::string name = vocabulary::info(estimator).name;
    if (!choice.best)
      throw SynthesisFailure("calibration of " + name + " for " + to_string(setup.plant) + " " +
                             setup.scenario.name + ": every candidate of the grid " +
                             (by_design ? "is infeasible or diverges" : "diverges") +
                             " on the calibration trials");
    const Candidate& best = *choice.best;
    record[name] = {{"candidates", choice.tried}, {"chosen", best.settings}};
    if (by_design) record[name]["current_form_fallback"] = grid.current_form_fallback;
    // Where the optimum still sits on an edge of what was tried (a hard limit), and the
    // evaluation budget: the initial grid's candidates and those added beyond its edges.
    const auto extension = extensions.find(estimator);
    const nlohmann::json edges = extension == extensions.end()
                                     ? nlohmann::json::array()
                                     : grid_edges(extension->second, best);
    record[name]["grid_edges"] = edges;
    record[name]["at_grid_edge"] = !edges.empty();
    const auto count = [](const std::map<EstimatorId, std::int64_t>& m, EstimatorId id) {
      const auto found = m.find(id);
      return found == m.end() ? std::int64_t{0} : found->second;
    };
    record[name]["grid_candidates"] = count(grid.initial, estimator);
    record[name]["extended_candidates"] = count(grid.extended, estimator);
    record[name]["chosen"]["criterion"] = choice.best_criterion;
    if (by_design) {
      setup.L1 = best.design->L1;
      setup.L2 = best.design->L2;
      setup.gamma = best.design->gamma;
      setup.noise_weight = best.design->result.problem.noise_weight;
      outcome.hinf_design = *best.design;
    } else {
      setup.plans.set(estimator, best.plan->clone());
    }
  }
  outcome.record = std::move(record);
  return outcome;
}

}  // namespace

const std::optional<DesignedObserver>& Calibrator::design(const DesignKey& key) {
  {
    const std::lock_guard<std::mutex> lock(designs_mutex_);
    const auto found = designs_.find(key);
    if (found != designs_.end()) return found->second;
  }
  const auto& [phi_gain, radius, alpha, weight, measurement] = key;
  Config candidate = config_;
  candidate.synthesis.disk = true;
  candidate.synthesis.disk_radius = radius;
  candidate.synthesis.alpha = alpha;
  candidate.synthesis.noise_weight = weight;
  std::optional<DesignedObserver> designed;
  try {
    designed = design_observer(candidate, measurement, phi_gain);
  } catch (const SynthesisFailure&) {
    // An infeasible or uncertified candidate is not a candidate; the record says so.
  }
  // Two threads may have designed the same key; the synthesis is deterministic, so either
  // result is the same, and the first stored stays.
  const std::lock_guard<std::mutex> lock(designs_mutex_);
  return designs_.emplace(key, std::move(designed)).first->second;
}

CalibrationOutcome Calibrator::calibrate(TrialSetup& setup, double phi_gain) {
  CandidateGrid grid;
  grid.candidates = plan_candidates(config_, setup, grid);
  std::map<EstimatorId, Extension> extensions;
  for (const EstimatorDescriptor& d : estimator_descriptors())
    if (runs(config_, d.id) && config_.estimator_settings.at(d.id).tuning() == Tuning::Candidates)
      extensions[d.id] = Extension(d.id, setup.plans.at(d.id).tuning_axes(config_.calibration));
  const DesignLookup grid_design = [&](double radius, double alpha,
                                       double weight) -> const std::optional<DesignedObserver>& {
    return design({phi_gain, radius, alpha, weight, setup.scenario.measurement});
  };
  if (runs(config_, EstimatorId::Hinf) &&
      config_.estimator_settings.at(EstimatorId::Hinf).tuning() == Tuning::Design) {
    const HinfSettings& h = config_.settings<HinfSettings>();
    add_hinf_candidates(h, setup, grid_design, grid);
    extensions[EstimatorId::Hinf] = Extension(EstimatorId::Hinf, h.tuning_axes());
  }
  if (grid.candidates.empty() && grid.infeasible.empty()) return {};
  for (const Candidate& c : grid.candidates) extensions.at(c.estimator).add(c.settings);
  for (const nlohmann::json& point : grid.infeasible) extensions.at(EstimatorId::Hinf).add(point);
  std::vector<PlantRecording> recordings;  // the plant steps once per calibration trial
  const sim::State weights = criterion_weights(config_.calibration, setup);
  const std::int64_t plant_failures =
      run_calibration_trials(config_, setup, weights, grid.candidates, recordings);

  // Grids without edges: while an estimator's best candidate sits on an edge of what was
  // tried, or has an untried one-step neighbour, next_points() are tried on the same trials.
  const EstimatorCase estimator_case = setup.estimator_case();
  int rounds = 0;
  for (; rounds < kMaxSearchRounds; ++rounds) {
    std::vector<Candidate> added;
    bool tried_any = false;
    for (auto& [id, extension] : extensions) {
      const Candidate* best = best_candidate(grid.candidates, id);
      if (!best) continue;
      for (const nlohmann::json& point : next_points(extension, *best)) {
        extension.add(point);
        tried_any = true;
        if (id == EstimatorId::Hinf) {
          add_hinf_point(point, design_at(grid_design, point), setup, grid, added);
          continue;
        }
        Candidate c;
        c.estimator = id;
        c.settings = point;
        c.plan = setup.plans.at(id).candidate_at(point);
        c.instance = c.plan->make_batch(estimator_case);
        added.push_back(std::move(c));
      }
    }
    if (!tried_any) break;
    if (added.empty()) continue;
    run_calibration_trials(config_, setup, weights, added, recordings);
    for (Candidate& c : added) {
      ++grid.extended[c.estimator];
      grid.candidates.push_back(std::move(c));
    }
  }
  CalibrationOutcome outcome =
      choose_and_record(config_.calibration, setup, weights, grid, extensions, plant_failures);
  outcome.record["search_rounds"] = rounds;
  outcome.record["conditions"] = to_json(config_.tuning_of(setup.scenario));
  return outcome;
}

}  // namespace hinfmc::study
