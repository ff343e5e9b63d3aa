#include "hinfmc/model/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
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

/// One candidate of one estimator: its settings in words and its running score.
struct Candidate {
  EstimatorId estimator = EstimatorId::Hinf;
  nlohmann::json settings;
  std::unique_ptr<EstimatorPlan> plan;       ///< Tuning::Candidates
  bool at_grid_edge = false;                 ///< Tuning::Candidates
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
};

/// The candidates of every estimator the campaign runs whose plan gives them (a tuned
/// filter: each q_d of the grid for each Q_d structure tried), in registry order.
std::vector<Candidate> plan_candidates(const Config& config, const TrialSetup& setup) {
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
      c.at_grid_edge = tried.at_grid_edge;
      c.instance = c.plan->make_batch(estimator_case);
      candidates.push_back(std::move(c));
    }
  }
  return candidates;
}

/// The certified design of one (disk radius, α, noise weight) of the grid, or nothing.
using DesignLookup = std::function<const std::optional<DesignedObserver>&(
    double radius, double alpha, double weight)>;

/// The calibrated observer's candidates, one per certified (r, α, w) of [hinf]'s grids,
/// appended to `grid`; the rest go to its `infeasible` with the reason.
void add_hinf_candidates(const HinfSettings& h, const TrialSetup& setup, const DesignLookup& design,
                         CandidateGrid& grid) {
  struct Certified {
    nlohmann::json settings;
    const DesignedObserver* design;
  };
  std::vector<Certified> certified;
  bool any_contracting = false;
  for (double radius : h.disk_radii)
    for (double alpha : h.alphas)
      for (double weight : h.noise_weights) {
        const nlohmann::json tried = {
            {"disk_radius", radius}, {"alpha", alpha}, {"noise_weight", weight}};
        const std::optional<DesignedObserver>& d = design(radius, alpha, weight);
        if (!d) {
          nlohmann::json out = tried;
          out["reason"] = "LMI infeasible or not certified";
          grid.infeasible.push_back(out);
          continue;
        }
        certified.push_back({tried, &*d});
        any_contracting = any_contracting || d->current_form_bound < 1;
      }
  // A candidate must be certified twice: by its LMI, and as the discrete observer that runs
  // (its current-form error map a contraction for every ρ). When no LMI-certified
  // candidate passes the second test (the bound is sufficient, not necessary: with angles
  // only it exceeds 1 for the whole default grid), the LMI-certified ones compete and the
  // record says that none is certified contracting in its current form.
  grid.current_form_fallback = !certified.empty() && !any_contracting;
  for (const Certified& c : certified) {
    const DesignedObserver& d = *c.design;
    if (!grid.current_form_fallback && !(d.current_form_bound < 1)) {
      nlohmann::json out = c.settings;
      out["reason"] = "current-form bound " + setting_text(d.current_form_bound) + " >= 1";
      grid.infeasible.push_back(out);
      continue;
    }
    TrialSetup with_gains = setup;
    with_gains.L1 = d.L1;
    with_gains.L2 = d.L2;
    Candidate candidate;
    candidate.estimator = EstimatorId::Hinf;
    candidate.settings = c.settings;
    candidate.design = &d;
    candidate.instance = make_estimator(with_gains, EstimatorId::Hinf);
    candidate.settings["gamma"] = d.gamma;
    if (grid.current_form_fallback) candidate.settings["current_form_bound"] = d.current_form_bound;
    grid.candidates.push_back(std::move(candidate));
  }
}

/// Runs every candidate on the same calibration trials (the criterion window from `from`),
/// adding each trial's criterion to its criterion_sum or marking it diverged. Returns the
/// number of trials skipped because the plant left its envelope; InputError when that is
/// every one.
std::int64_t run_calibration_trials(const Config& config, const TrialSetup& setup,
                                    std::vector<Candidate>& candidates) {
  const CalibrationSettings& settings = config.calibration;
  TrialSetup calibration_setup = setup;
  calibration_setup.metrics.steady_from = settings.from;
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
      batch =
          run_trials_with(calibration_setup, config.campaign.seed, indices, workspace, instances);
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
      for (double rmse : outcome.metrics[vocabulary::MetricId::SteadyRmse])
        candidates[c].criterion_sum += rmse * rmse;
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
    if (!c.diverged && criterion < choice.best_criterion) {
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
                                     const CandidateGrid& grid, std::int64_t plant_failures) {
  nlohmann::json record = {{"plant", to_string(setup.plant)},
                           {"scenario", setup.scenario.name},
                           {"measurement", to_string(setup.scenario.measurement)},
                           {"trials", settings.trials},
                           {"from", settings.from},
                           {"first_trial_index", kCalibrationFirstIndex},
                           {"rule",
                            "smallest mean over calibration trials of sum_j mean_{t >= from} "
                            "(x_j - xhat_j)^2; candidates that diverge in any trial are out"}};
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
    if (by_design)
      record[name]["current_form_fallback"] = grid.current_form_fallback;
    else  // a value at the grid's end may be a grid too narrow, not an optimum
      record[name]["at_grid_edge"] = best.at_grid_edge;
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
  auto found = designs_.find(key);
  if (found != designs_.end()) return found->second;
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
  return designs_.emplace(key, std::move(designed)).first->second;
}

CalibrationOutcome Calibrator::calibrate(TrialSetup& setup, double phi_gain) {
  CandidateGrid grid;
  grid.candidates = plan_candidates(config_, setup);
  if (runs(config_, EstimatorId::Hinf) &&
      config_.estimator_settings.at(EstimatorId::Hinf).tuning() == Tuning::Design) {
    const DesignLookup grid_design = [&](double radius, double alpha,
                                         double weight) -> const std::optional<DesignedObserver>& {
      return design({phi_gain, radius, alpha, weight, setup.scenario.measurement});
    };
    add_hinf_candidates(config_.settings<HinfSettings>(), setup, grid_design, grid);
  }
  if (grid.candidates.empty() && grid.infeasible.empty()) return {};
  const std::int64_t plant_failures = run_calibration_trials(config_, setup, grid.candidates);
  return choose_and_record(config_.calibration, setup, grid, plant_failures);
}

}  // namespace hinfmc::study
