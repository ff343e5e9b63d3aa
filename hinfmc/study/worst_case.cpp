#include "hinfmc/study/worst_case.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

double spectral_norm(const sim::StateMatrix& M) {
  return M.isZero(0.0) ? 0.0 : Eigen::JacobiSVD<sim::StateMatrix>(M).singularValues()[0];
}

/// θ ↔ TrialOverride (the box of worst_case.hpp).
class Parametrization {
 public:
  Parametrization(const TrialSetup& setup, const WorstCaseSettings& s) : setup_(setup), s_(s) {
    if (s.payload_hi > s.payload_lo) add(s.payload_lo, s.payload_hi, payload_);
    if (s.delta_a_bound > 0) {
      add(0, 1, scale_);
      for (int k = 0; k < 16; ++k) add(-1, 1, k == 0 ? direction_ : unused_);
    }
    if (s.initial_error > 0)
      for (int j = 0; j < 4; ++j) add(-s.initial_error, s.initial_error, j == 0 ? error_ : unused_);
  }

  std::size_t size() const { return lower_.size(); }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }

  TrialOverride to_override(const std::vector<double>& theta) const {
    TrialOverride o;
    o.payload = payload_ >= 0 ? theta[static_cast<std::size_t>(payload_)] : s_.payload_lo;
    sim::StateMatrix delta = sim::StateMatrix::Zero();
    if (scale_ >= 0) {
      sim::StateMatrix G;
      for (int k = 0; k < 16; ++k)
        G(k / 4, k % 4) = theta[static_cast<std::size_t>(direction_ + k)];
      const double norm = spectral_norm(G);
      if (norm > 0) delta = (theta[static_cast<std::size_t>(scale_)] * s_.delta_a_bound / norm) * G;
    }
    o.delta_a = delta;
    if (error_ >= 0) {
      sim::State e;
      for (int j = 0; j < 4; ++j) e[j] = theta[static_cast<std::size_t>(error_ + j)];
      o.x_hat0 = sim::State(setup_.scenario.x0 + e);
    }
    return complete(o);
  }

  /// The θ nearest an override (a start): its payload clamped to the box, its ΔA₀ as
  /// (‖ΔA₀‖ / bound, ΔA₀ / max |entry|), its initial error clamped.
  std::vector<double> from_override(const TrialOverride& o) const {
    std::vector<double> theta(size());
    if (payload_ >= 0)
      theta[static_cast<std::size_t>(payload_)] =
          std::clamp(o.payload.value_or(s_.payload_lo), s_.payload_lo, s_.payload_hi);
    if (scale_ >= 0) {
      const sim::StateMatrix delta = o.delta_a.value_or(sim::StateMatrix::Zero());
      const double largest = delta.cwiseAbs().maxCoeff();
      theta[static_cast<std::size_t>(scale_)] =
          std::clamp(spectral_norm(delta) / s_.delta_a_bound, 0.0, 1.0);
      for (int k = 0; k < 16; ++k)
        theta[static_cast<std::size_t>(direction_ + k)] =
            largest > 0 ? delta(k / 4, k % 4) / largest : (k % 5 == 0 ? 1.0 : 0.0);
    }
    if (error_ >= 0) {
      const sim::State e = o.x_hat0.value_or(setup_.scenario.x_hat0) - setup_.scenario.x0;
      for (int j = 0; j < 4; ++j)
        theta[static_cast<std::size_t>(error_ + j)] =
            std::clamp(e[j], -s_.initial_error, s_.initial_error);
    }
    return theta;
  }

  /// What every evaluation fixes beyond θ: x̂₀ = x₀ for the L2 gain.
  TrialOverride complete(TrialOverride o) const {
    if (s_.objective == WorstCaseObjective::L2Gain) o.x_hat0 = setup_.scenario.x0;
    return o;
  }

 private:
  void add(double lo, double hi, int& first) {
    if (first < 0) first = static_cast<int>(lower_.size());
    lower_.push_back(lo);
    upper_.push_back(hi);
  }
  const TrialSetup& setup_;
  const WorstCaseSettings& s_;
  int payload_ = -1, scale_ = -1, direction_ = -1, error_ = -1, unused_ = -1;
  std::vector<double> lower_, upper_;
};

std::string nlopt_status(nlopt::result result) {
  switch (result) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "stopval reached";
    case nlopt::FTOL_REACHED:
      return "ftol reached";
    case nlopt::XTOL_REACHED:
      return "xtol reached";
    case nlopt::MAXEVAL_REACHED:
      return "evaluation budget used";
    case nlopt::MAXTIME_REACHED:
      return "time limit";
    default:
      return "failure " + std::to_string(static_cast<int>(result));
  }
}

/// The evaluations of one search: the budget, the history and the best point.
class Search {
 public:
  Search(const TrialSetup& setup, std::uint64_t seed, const WorstCaseSettings& settings,
         TrialWorkspace& workspace)
      : setup_(setup), seed_(seed), settings_(settings), workspace_(workspace) {}

  /// The objective at `o` (recorded); −∞ to the optimizer when the plant itself failed.
  double evaluate(const TrialOverride& o, const std::string& stage) {
    double value = kNaN;
    try {
      const TrialResult r =
          run_trial(setup_, seed_, settings_.noise_trial, workspace_, nullptr, &o);
      value = worst_case_objective(r, settings_);
    } catch (const std::exception&) {
      workspace_ = TrialWorkspace{sim::Arm(setup_.nominal_arm)};  // Simbody may be mid-step
    }
    const bool better = !std::isnan(value) && (history_.empty() || !(value <= best_value_));
    if (better) {
      best_value_ = value;
      best_ = o;
      found_by_ = stage;
    }
    history_.push_back({static_cast<std::int64_t>(history_.size()) + 1, stage, value,
                        std::isnan(best_value_) ? kNaN : best_value_});
    if (value == kInf) diverged_ = true;
    return value;
  }

  bool diverged() const { return diverged_; }
  double best_value() const { return best_value_; }
  const TrialOverride& best() const { return best_; }
  const std::string& found_by() const { return found_by_; }
  std::vector<WorstCaseEvaluation>& history() { return history_; }
  std::int64_t used() const { return static_cast<std::int64_t>(history_.size()); }

 private:
  const TrialSetup& setup_;
  std::uint64_t seed_;
  const WorstCaseSettings& settings_;
  TrialWorkspace& workspace_;
  std::vector<WorstCaseEvaluation> history_;
  double best_value_ = kNaN;
  TrialOverride best_;
  std::string found_by_;
  bool diverged_ = false;
};

struct StageContext {
  Search* search;
  const Parametrization* box;
  std::string stage;
  nlopt::opt* opt;
};

double stage_objective(const std::vector<double>& theta, std::vector<double>&, void* data) {
  auto* c = static_cast<StageContext*>(data);
  const double value = c->search->evaluate(c->box->to_override(theta), c->stage);
  if (value == kInf) c->opt->force_stop();  // divergence: nothing can be worse
  // A failed plant or an undefined objective is no candidate: the optimizer is steered away
  // by a finite value below everything seen (BOBYQA fits a quadratic model to the values, and
  // −DBL_MAX would overflow it).
  if (std::isnan(value)) {
    const double best = c->search->best_value();
    return std::isfinite(best) ? best - 10 * (std::abs(best) + 1) : -1e6;
  }
  return std::min(value, 1e300);
}

/// Runs one NLopt stage from `theta` with `budget` evaluations; returns its status.
std::string run_stage(nlopt::algorithm algorithm, const std::string& stage,
                      std::vector<double> theta, std::int64_t budget, Search& search,
                      const Parametrization& box) {
  if (budget < 1 || box.size() == 0 || search.diverged()) return "not run";
  nlopt::opt opt(algorithm, static_cast<unsigned>(box.size()));
  opt.set_lower_bounds(box.lower());
  opt.set_upper_bounds(box.upper());
  opt.set_maxeval(static_cast<int>(budget));
  opt.set_xtol_rel(1e-10);
  if (algorithm == nlopt::GN_CRS2_LM) {
    const auto n = static_cast<std::int64_t>(box.size());
    opt.set_population(static_cast<unsigned>(std::max(n + 2, std::min(10 * (n + 1), budget / 2))));
  } else {
    std::vector<double> step(box.size());
    for (std::size_t i = 0; i < step.size(); ++i) step[i] = 0.1 * (box.upper()[i] - box.lower()[i]);
    opt.set_initial_step(step);
  }
  StageContext context{&search, &box, stage, &opt};
  opt.set_max_objective(stage_objective, &context);
  double value = 0;
  try {
    return nlopt_status(opt.optimize(theta, value));
  } catch (const nlopt::forced_stop&) {
    return "stopped: the estimator diverged";
  } catch (const nlopt::roundoff_limited&) {
    return "roundoff limited";
  } catch (const std::exception& e) {
    return std::string("failed: ") + e.what();
  }
}

}  // namespace

std::string to_string(WorstCaseObjective objective) {
  switch (objective) {
    case WorstCaseObjective::SteadyRmse:
      return "steady-rmse";
    case WorstCaseObjective::L2Gain:
      return "l2-gain";
    case WorstCaseObjective::RmseRatio:
      return "ratio";
  }
  return "steady-rmse";
}

void WorstCaseSettings::validate() const {
  auto fail = [](const std::string& field, const std::string& value, const std::string& expected) {
    throw InvalidSetting(field, value, expected);
  };
  if (state < 0 || state > 4) fail("state", std::to_string(state), "1 to 4, or all");
  if (evaluations < 20 || evaluations > 10000000)
    fail("evaluations", std::to_string(evaluations), "20 to 10000000");
  if (!(global_share >= 0 && global_share <= 1))
    fail("global_share", setting_text(global_share), "0 to 1");
  if (!(payload_lo >= 0 && payload_hi >= payload_lo))
    fail("payload", setting_text(payload_lo) + ".." + setting_text(payload_hi),
         "0 <= lo <= hi (kg)");
  if (!(delta_a_bound >= 0)) fail("delta_a_bound", setting_text(delta_a_bound), "a bound >= 0");
  if (!(initial_error >= 0)) fail("initial_error", setting_text(initial_error), "a bound >= 0");
  if (objective == WorstCaseObjective::RmseRatio && (!versus || *versus == estimator))
    fail("versus", versus ? vocabulary::info(*versus).name : "", "another estimator for the ratio");
  if (objective == WorstCaseObjective::L2Gain && estimator != vocabulary::EstimatorId::Hinf)
    fail("objective", "l2-gain", "the H∞ observer (its gain is what γ bounds)");
}

double worst_case_objective(const TrialResult& result, const WorstCaseSettings& settings) {
  auto rmse = [&](vocabulary::EstimatorId id) {
    const EstimatorOutcome* o = result.outcome(id);
    if (!o) return kNaN;
    if (o->diverged) return kInf;
    const auto& values = o->metrics[vocabulary::MetricId::SteadyRmse];
    if (settings.state > 0) return values[static_cast<std::size_t>(settings.state - 1)];
    double sum = 0;
    for (double v : values) sum += v * v;
    return std::sqrt(sum);
  };
  switch (settings.objective) {
    case WorstCaseObjective::SteadyRmse:
      return rmse(settings.estimator);
    case WorstCaseObjective::L2Gain: {
      const EstimatorOutcome* o = result.outcome(vocabulary::EstimatorId::Hinf);
      if (o && o->diverged) return kInf;
      return result.l2_gain;
    }
    case WorstCaseObjective::RmseRatio: {
      const double a = rmse(settings.estimator);
      const double b = settings.versus ? rmse(*settings.versus) : kNaN;
      if (std::isinf(b)) return kNaN;  // the reference diverged: no ratio
      if (std::isinf(a)) return kInf;
      return b > 0 ? a / b : kNaN;
    }
  }
  return kNaN;
}

WorstCaseResult search_worst_case(const TrialSetup& setup, std::uint64_t seed,
                                  const WorstCaseSettings& settings, TrialWorkspace& workspace) {
  settings.validate();
  const Parametrization box(setup, settings);
  Search search(setup, seed, settings, workspace);
  WorstCaseResult result;
  result.best_start = kNaN;
  // The starts, exactly as given (a Monte Carlo trial replays bit for bit).
  for (const TrialOverride& start : settings.starts) {
    const double value = search.evaluate(box.complete(start), "start");
    if (!std::isnan(value) && !(value <= result.best_start)) result.best_start = value;
    if (search.diverged()) break;
  }
  if (box.size() == 0 && settings.starts.empty()) search.evaluate(box.to_override({}), "start");
  nlopt::srand(seed);
  const std::int64_t remaining = settings.evaluations - search.used();
  const auto global_budget =
      static_cast<std::int64_t>(std::floor(settings.global_share * static_cast<double>(remaining)));
  // The global stage starts from the box's centre (CRS2 draws its population itself).
  std::vector<double> centre(box.size());
  for (std::size_t i = 0; i < centre.size(); ++i)
    centre[i] = 0.5 * (box.lower()[i] + box.upper()[i]);
  result.global_status = run_stage(nlopt::GN_CRS2_LM, "global", centre, global_budget, search, box);
  // The local polish: from the best point so far, then from the best start when it differs.
  std::vector<std::vector<double>> local_starts;
  if (search.used() > 0) local_starts.push_back(box.from_override(search.best()));
  if (!settings.starts.empty() && search.found_by() != "start") {
    std::size_t best_start = 0;
    double best = -kInf;
    for (std::size_t i = 0; i < settings.starts.size(); ++i) {
      const double v = search.history()[i].value;
      if (!std::isnan(v) && v > best) {
        best = v;
        best_start = i;
      }
    }
    local_starts.push_back(box.from_override(settings.starts[best_start]));
  }
  for (std::size_t i = 0; i < local_starts.size(); ++i) {
    const std::int64_t left = settings.evaluations - search.used();
    const std::int64_t budget = left / static_cast<std::int64_t>(local_starts.size() - i);
    const std::string status =
        run_stage(nlopt::LN_BOBYQA, "local", local_starts[i], budget, search, box);
    result.local_status += (result.local_status.empty() ? "" : "; ") + status;
  }
  if (std::isnan(search.best_value()))
    throw InputError("worst-case search: every one of the " + std::to_string(search.used()) +
                     " objective evaluations failed (the plant left its envelope, or the objective "
                     "is undefined there); nothing to report");
  result.value = search.best_value();
  result.worst = search.best();
  result.found_by = search.found_by();
  result.diverged = search.diverged();
  result.history = std::move(search.history());
  result.trial = run_trial(setup, seed, settings.noise_trial, workspace, nullptr, &result.worst);
  return result;
}

}  // namespace hinfmc::study
