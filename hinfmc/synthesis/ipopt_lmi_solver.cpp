#include "hinfmc/synthesis/ipopt_lmi_solver.hpp"

#include <Eigen/Eigenvalues>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <utility>

#include "hinfmc/synthesis/log_det_barrier.hpp"

namespace hinfmc::synthesis {
namespace {

using Clock = std::chrono::steady_clock;

// Ipopt 3.11.9 + MUMPS is not reentrant: every solve holds this lock (see the header).
std::mutex& ipopt_mutex() {
  static std::mutex mutex;
  return mutex;
}

// One centering problem for Ipopt: minimize φ_τ(x) over x, no constraints, no bounds. The
// domain {G_k(x) ≻ 0} is enforced by failing evaluations outside it, which makes Ipopt's line
// search shorten the step. The objective is reported relative to the start point,
// cᵀ(x − x₀) − τ(log det(x) − log det(x₀)), so that decreases far below |φ_τ|·10⁻¹⁶ (the
// situation at small τ) remain visible to the line search.
//
// Ipopt stops on our criterion, not on its gradient tolerance: the Newton decrement of every
// accepted iterate is computed where Ipopt asks for its gradient (its convergence check does,
// before intermediate_callback; the Hessian computed there is cached for the eval_h that
// follows, the factor for the predictor after the centering), and the centering is done at the
// first iterate after the start with δ <= kCenteredDecrement (intermediate_callback returns false).
// Testing the iterate itself, not its predecessor and the step length, ends most centerings
// after one Newton step.
//
// Early stop (phase 1): when x[watch_index] < watch_threshold at a point inside the domain,
// that point is kept and Ipopt is stopped after the current iteration.
class CenteringNlp final : public Ipopt::TNLP {
 public:
  static constexpr double kCenteredDecrement = 0.4;

  CenteringNlp(LogDetBarrier& barrier, int watch_index, double watch_threshold)
      : barrier_(barrier), watch_index_(watch_index), watch_threshold_(watch_threshold) {}

  /// Prepares the next centering: minimize φ_tau from the strictly feasible `start`.
  void Reset(const Eigen::VectorXd& start, double tau) {
    start_ = start;
    tau_ = tau;
    x_ = start;
    barrier_.SetPoint(start_);
    start_log_det_ = barrier_.LogDet();
    loaded_ = false;
    decrement_ = std::numeric_limits<double>::infinity();
    centered_ = false;
    status_ = Ipopt::INTERNAL_ERROR;
    iterations_ = 0;
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = static_cast<Ipopt::Index>(start_.size());
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = static_cast<Ipopt::Index>(barrier_.hessian_rows().size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number*, Ipopt::Number*) override {
    std::fill(x_l, x_l + n, -2e19);
    std::fill(x_u, x_u + n, 2e19);
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) std::copy(start_.data(), start_.data() + n, x);
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
              Ipopt::Number& obj_value) override {
    if (!Load(n, x, new_x)) return false;
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    obj_value = barrier_.objective().dot(xv - start_) - tau_ * (barrier_.LogDet() - start_log_det_);
    if (watch_index_ >= 0 && watched_.size() == 0 && x[watch_index_] < watch_threshold_) {
      watched_ = xv;
    }
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad_f) override {
    if (!Load(n, x, new_x)) return false;
    const Eigen::VectorXd g = barrier_.Gradient(tau_);
    std::copy(g.data(), g.data() + n, grad_f);
    decrement_ = barrier_.NewtonDecrement(tau_);
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override {
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index*, Ipopt::Index*, Ipopt::Number*) override {
    return true;
  }

  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override {
    if (values == nullptr) {
      std::copy(barrier_.hessian_rows().begin(), barrier_.hessian_rows().end(), iRow);
      std::copy(barrier_.hessian_cols().begin(), barrier_.hessian_cols().end(), jCol);
      return true;
    }
    if (!Load(n, x, new_x)) return false;
    const std::vector<double>& H = barrier_.BarrierHessianValues();
    const double scale = obj_factor * tau_;
    for (size_t k = 0; k < H.size(); ++k) values[k] = scale * H[k];
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = static_cast<int>(iter);
    centered_ = iter > 0 && decrement_ <= kCenteredDecrement;
    return watched_.size() == 0 && !centered_;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

  const Eigen::VectorXd& x() const { return x_; }
  /// The first point that met the early-stop condition (empty when none did).
  const Eigen::VectorXd& watched() const { return watched_; }
  Ipopt::SolverReturn status() const { return status_; }
  /// Ipopt was stopped by the Newton-decrement criterion.
  bool centered() const { return centered_; }
  int iterations() const { return iterations_; }

 private:
  bool Load(Ipopt::Index n, const Ipopt::Number* x, bool new_x) {
    if (new_x || !loaded_) {
      loaded_ = barrier_.SetPoint(Eigen::Map<const Eigen::VectorXd>(x, n));
    }
    return loaded_;
  }

  LogDetBarrier& barrier_;
  Eigen::VectorXd start_;
  double start_log_det_ = 0.0;
  double tau_ = 1.0;
  Eigen::VectorXd x_;
  bool loaded_ = false;
  int watch_index_;
  double watch_threshold_;
  Eigen::VectorXd watched_;
  double decrement_ = std::numeric_limits<double>::infinity();  // At the last gradient point.
  bool centered_ = false;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  int iterations_ = 0;
};

// Shared limits of one solve_lmi call.
struct Budget {
  const SolverOptions& options;
  Clock::time_point start;
  int iterations = 0;
  int centerings = 0;

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
  int iterations_left() const { return options.max_iterations - iterations; }
  double seconds_left() const { return options.max_seconds - elapsed(); }
};

// Outcome of following a central path.
struct PathOutcome {
  SolverStatus status = SolverStatus::NumericalFailure;
  std::string reason;
  Eigen::VectorXd x;
  double tau = 0.0;
  double gap = 0.0;       // Gap bound at x (see the loop).
  double residual = 0.0;  // ‖∇φ_τ(x)‖∞.
};

std::string ipopt_status_name(Ipopt::SolverReturn status) {
  switch (status) {
    case Ipopt::SUCCESS:
      return "success";
    case Ipopt::MAXITER_EXCEEDED:
      return "maximum iterations exceeded";
    case Ipopt::CPUTIME_EXCEEDED:
      return "maximum CPU time exceeded";
    case Ipopt::STOP_AT_TINY_STEP:
      return "search direction too small";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return "acceptable point";
    case Ipopt::LOCAL_INFEASIBILITY:
      return "local infeasibility";
    case Ipopt::USER_REQUESTED_STOP:
      return "user requested stop";
    case Ipopt::FEASIBLE_POINT_FOUND:
      return "feasible point found";
    case Ipopt::DIVERGING_ITERATES:
      return "diverging iterates";
    case Ipopt::RESTORATION_FAILURE:
      return "restoration failure";
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return "error in step computation";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "invalid number detected";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
      return "too few degrees of freedom";
    case Ipopt::INVALID_OPTION:
      return "invalid option";
    case Ipopt::OUT_OF_MEMORY:
      return "out of memory";
    case Ipopt::INTERNAL_ERROR:
      return "internal error";
    case Ipopt::UNASSIGNED:
      return "unassigned";
  }
  return "unknown";
}

// What ends a path early (phase 1): x[index] < threshold at any point inside the domain, or
// stop(x, τ·Σ size_k) after a centering.
struct EarlyStop {
  int index = -1;
  double threshold = 0.0;
  std::function<bool(const Eigen::VectorXd&, double)> stop;
};

// Follows the central path of one LMI problem from a strictly feasible point (see
// follow_central_path): owns the barrier and Ipopt's centering problem of the path, and the
// point x, barrier weight τ and last reduction factor β reached so far.
class CentralPathFollower {
 public:
  CentralPathFollower(Ipopt::IpoptApplication& ipopt, const LmiProblem& lmi,
                      const SolverOptions& options, Budget& budget, const char* phase,
                      const EarlyStop& early)
      : ipopt_(ipopt),
        options_(options),
        budget_(budget),
        phase_(phase),
        early_(early),
        barrier_(lmi, options.margin),
        // One TNLP per path: Ipopt re-solves it (ReOptimizeTNLP) with its structures kept.
        nlp_(new CenteringNlp(barrier_, early.index, early.threshold)),
        first_centering_(budget.centerings) {}

  PathOutcome Follow(Eigen::VectorXd x) {
    if (!barrier_.SetPoint(x)) {
      outcome_.reason = std::string(phase_) + ": start point is not strictly feasible";
      return outcome_;
    }
    x_ = std::move(x);
    tau_ = InitialWeight();
    start_objective_ = std::abs(barrier_.objective().dot(x_));
    beta_ = options_.barrier_reduction;
    for (;;) {
      if (early_.index >= 0 && x_(early_.index) < early_.threshold) return StoppedByPredictor();
      if (BudgetSpent()) return outcome_;
      const Ipopt::SolverReturn status = Center();
      const CenteredPoint point = Measure();
      Print(status, point);
      if (Ends(status, point)) return outcome_;
      last_good_ = outcome_;
      Predict();
    }
  }

 private:
  // What a centering reached besides the outcome's fields.
  struct CenteredPoint {
    double delta;      // Newton decrement at x for τ.
    double objective;  // cᵀx.
  };

  // The barrier weight of the first centering, at the start point (loaded in the barrier).
  double InitialWeight() {
    const Eigen::VectorXd& c = barrier_.objective();
    const double degree = barrier_.barrier_degree();
    double tau = std::max(1.0, std::abs(c.dot(x_))) / degree;
    if (budget_.centerings == 0) {
      // The very first path starts from the caller's hint, which can be far from its central
      // path: take the weight that minimizes ∇φ_τᵀ∇²φ_τ⁻¹∇φ_τ (= τδ², the Newton step's length
      // in the metric of ∇²φ_τ) at x. With g = ∇B and H = ∇²B that is cᵀH⁻¹c/τ + 2cᵀH⁻¹g + τgᵀH⁻¹g,
      // least at τ = √(cᵀH⁻¹c / gᵀH⁻¹g), kept within 10^±4 of the default weight above. Measured
      // over the CSDP agreement instances: this saves 3 of the arm's 29 iterations; the minimizer
      // of δ itself (−cᵀH⁻¹c / cᵀH⁻¹g when that is positive) costs 5 % more iterations in all,
      // and this rule on every path (later paths start from a central point of the one before)
      // costs 28 % more.
      Eigen::VectorXd gradient = barrier_.Gradient(1.0) - c;
      Eigen::VectorXd h_c = c;
      Eigen::VectorXd h_g = gradient;
      if (barrier_.SolveHessian(1.0, h_c) && barrier_.SolveHessian(1.0, h_g)) {
        const double shortest_step_tau = std::sqrt(c.dot(h_c) / gradient.dot(h_g));
        if (std::isfinite(shortest_step_tau) && shortest_step_tau > 0.0) {
          tau = std::clamp(shortest_step_tau, 1e-4 * tau, 1e4 * tau);
        }
      }
    }
    return tau;
  }

  // The predictor already reached the early-stop region (phase 1: a strictly feasible point
  // with room); a centering would stop at its start point.
  PathOutcome StoppedByPredictor() {
    outcome_.x = x_;
    outcome_.tau = tau_;
    outcome_.gap = std::numeric_limits<double>::infinity();
    barrier_.SetPoint(x_);
    outcome_.residual = barrier_.Gradient(tau_).lpNorm<Eigen::Infinity>();
    outcome_.status = SolverStatus::Optimal;
    outcome_.reason = std::string(phase_) + ": stop condition met by the predictor";
    return outcome_;
  }

  // Whether the iterations or the time of the budget are spent (the outcome then says which).
  bool BudgetSpent() {
    if (budget_.iterations_left() <= 0) {
      outcome_.status = SolverStatus::IterationLimit;
      outcome_.reason = std::string(phase_) + ": " + std::to_string(options_.max_iterations) +
                        " Ipopt iterations used before the tolerance was reached";
      return true;
    }
    if (budget_.seconds_left() <= 0.0) {
      outcome_.status = SolverStatus::TimeLimit;
      outcome_.reason = std::string(phase_) + ": time limit of " +
                        std::to_string(options_.max_seconds) + " s reached";
      return true;
    }
    return false;
  }

  // One centering by Ipopt at τ from x, counted in the budget; x becomes the point it reached
  // when that is inside the domain. Returns Ipopt's status.
  Ipopt::SolverReturn Center() {
    ipopt_.Options()->SetIntegerValue("max_iter", budget_.iterations_left());
    ipopt_.Options()->SetNumericValue("max_cpu_time", std::max(1e-3, budget_.seconds_left()));
    nlp_->Reset(x_, tau_);
    if (budget_.centerings == first_centering_) {
      ipopt_.OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp_)));
    } else {
      ipopt_.ReOptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp_)));
    }
    budget_.iterations += nlp_->iterations();
    budget_.centerings += 1;

    const Ipopt::SolverReturn status = nlp_->status();
    if (nlp_->watched().size() == x_.size()) {
      x_ = nlp_->watched();
    } else if (nlp_->x().size() == x_.size() && nlp_->x().allFinite() &&
               barrier_.SetPoint(nlp_->x())) {
      x_ = nlp_->x();
    }
    return status;
  }

  // The outcome at the centered x: its gap bound and dual residual.
  CenteredPoint Measure() {
    const double degree = barrier_.barrier_degree();
    barrier_.SetPoint(x_);
    const Eigen::VectorXd g = barrier_.Gradient(tau_);
    const double delta = barrier_.NewtonDecrement(tau_);
    // Gap bound at an approximate central point (Nesterov–Nemirovski): for δ < 1,
    // cᵀx − p* <= τ(ν + (δ + √ν)δ/(1 − δ)) with ν = Σ size_k.
    const double gap = delta < 1.0
                           ? tau_ * (degree + (delta + std::sqrt(degree)) * delta / (1.0 - delta))
                           : std::numeric_limits<double>::infinity();
    const double objective = barrier_.objective().dot(x_);
    outcome_.x = x_;
    outcome_.tau = tau_;
    outcome_.gap = gap;
    outcome_.residual = g.lpNorm<Eigen::Infinity>();
    return {delta, objective};
  }

  void Print(Ipopt::SolverReturn status, const CenteredPoint& point) const {
    if (options_.print_level >= 1) {
      std::printf(
          "%s centering %d: tau %.3e objective %.15e gap %.2e decrement %.2e ipopt %s "
          "(%d it)\n",
          phase_, budget_.centerings, tau_, point.objective, outcome_.gap, point.delta,
          nlp_->centered() ? "centered" : ipopt_status_name(status).c_str(), nlp_->iterations());
    }
  }

  // Whether the path ends at the centered point (the outcome then says why).
  bool Ends(Ipopt::SolverReturn status, const CenteredPoint& point) {
    if (nlp_->watched().size() == x_.size() || (early_.stop && early_.stop(x_, outcome_.gap))) {
      outcome_.status = SolverStatus::Optimal;
      outcome_.reason = std::string(phase_) + ": stop condition met";
      return true;
    }
    if (status == Ipopt::DIVERGING_ITERATES ||
        point.objective < -1e12 * std::max(1.0, start_objective_)) {
      outcome_.status = SolverStatus::Unbounded;
      outcome_.reason = std::string(phase_) + ": objective decreased to " +
                        std::to_string(point.objective) +
                        " along the central path (Ipopt: " + ipopt_status_name(status) +
                        "): the objective is unbounded below on the feasible set";
      return true;
    }
    if (!(point.delta <= 0.5)) {
      CenteringFailed(status, point.delta);
      return true;
    }
    if (outcome_.gap <= options_.tolerance * std::max(std::abs(point.objective), 1e-9)) {
      outcome_.status = SolverStatus::Optimal;
      outcome_.reason = std::string(phase_) + ": duality-gap bound " +
                        std::to_string(outcome_.gap) + " within tolerance";
      return true;
    }
    return false;
  }

  // Ipopt could not center: the last well-centered point when its gap bound is acceptable,
  // else a failure named after Ipopt's status.
  void CenteringFailed(Ipopt::SolverReturn status, double delta) {
    if (last_good_.x.size() == x_.size() &&
        last_good_.gap <= options_.acceptable_tolerance *
                              std::max(std::abs(barrier_.objective().dot(last_good_.x)), 1e-9)) {
      outcome_ = last_good_;
      outcome_.status = SolverStatus::Optimal;
      outcome_.reason = std::string(phase_) + ": duality-gap bound " +
                        std::to_string(last_good_.gap) +
                        " within acceptable_tolerance; centering at the next barrier weight "
                        "failed numerically (Newton decrement " +
                        std::to_string(delta) + ")";
      return;
    }
    outcome_.status = status == Ipopt::MAXITER_EXCEEDED   ? SolverStatus::IterationLimit
                      : status == Ipopt::CPUTIME_EXCEEDED ? SolverStatus::TimeLimit
                                                          : SolverStatus::NumericalFailure;
    outcome_.reason = std::string(phase_) +
                      ": Ipopt could not center at tau = " + std::to_string(tau_) +
                      " (Newton decrement " + std::to_string(delta) +
                      ", Ipopt: " + ipopt_status_name(status) + ")";
  }

  // Predictor: the second-order Taylor expansion of the central path x(τ), defined by
  // c + τ∇B(x(τ)) = 0 with B = −Σ log det G_k. Differentiating once and twice,
  //   x' = ∇²B⁻¹c / τ²,   x'' = −2x'/τ − ∇²B⁻¹ D³B[x', x'],
  // and x(τ/β) ≈ x + Δx' + ½Δ²x'' with Δ = −τ(1 − 1/β). The longest step β (tried from 3× the
  // last one down by 2× per try, within [1.2, 10⁴]) whose predicted point is strictly feasible
  // and has Newton decrement <= kPredictedDecrement for τ/β is taken, so that Ipopt re-centers
  // in a few Newton steps. Without an acceptable β: τ/2, no predictor. The accepted point
  // stays loaded in the barrier, so Ipopt's first Hessian is the one computed here.
  // The second-order term costs one third-derivative evaluation and one more solve with the
  // factor at hand. It matters where the path bends: with the tangent alone, β was 1.5–4
  // mid-path; with it, the arm's phase 2 takes 10 centerings instead of 16, and the 22 CSDP
  // agreement instances need 23 % fewer Ipopt iterations in all. kPredictedDecrement was
  // swept over 0.9–3 on those instances: 2–3 give the arm's fewest iterations, and the total
  // varies by ±3 % over 1.5–3.
  void Predict() {
    constexpr double kPredictedDecrement = 2.0;
    bool predicted = false;
    Eigen::VectorXd velocity;
    Eigen::VectorXd acceleration;
    if (barrier_.CentralPathDerivatives(tau_, velocity, acceleration)) {
      for (double b = std::min(1e4, 3.0 * beta_); b >= 1.2 && !predicted; b /= 2.0) {
        const double step = -tau_ * (1.0 - 1.0 / b);
        const Eigen::VectorXd candidate = x_ + step * velocity + (0.5 * step * step) * acceleration;
        if (!barrier_.SetPoint(candidate)) continue;
        const double candidate_tau = tau_ / b;
        if (barrier_.NewtonDecrement(candidate_tau) <= kPredictedDecrement) {
          x_ = candidate;
          tau_ = candidate_tau;
          beta_ = b;
          predicted = true;
        }
      }
    }
    if (!predicted) {
      tau_ /= 2.0;
      beta_ = 2.0;
    }
  }

  Ipopt::IpoptApplication& ipopt_;
  const SolverOptions& options_;
  Budget& budget_;
  const char* phase_;
  const EarlyStop& early_;
  LogDetBarrier barrier_;
  Ipopt::SmartPtr<CenteringNlp> nlp_;
  const int first_centering_;
  Eigen::VectorXd x_;
  double tau_ = 0.0;
  double beta_ = 0.0;  // The last reduction factor of τ.
  double start_objective_ = 0.0;
  PathOutcome outcome_;
  PathOutcome last_good_;  // The last well-centered point.
};

// Follows the central path of `lmi` from the strictly feasible point x until the relative gap
// bound reaches the tolerance, or until `early` says so.
PathOutcome follow_central_path(Ipopt::IpoptApplication& ipopt, const LmiProblem& lmi,
                                const SolverOptions& options, Eigen::VectorXd x, Budget& budget,
                                const char* phase, const EarlyStop& early) {
  return CentralPathFollower(ipopt, lmi, options, budget, phase, early).Follow(std::move(x));
}

// The phase-1 problem: variables (x, s), blocks F_k(x) − s I (same strictness), the bound
// cᵀx <= U as a non-strict 1×1 block, objective s.
LmiProblem phase1_problem(const LmiProblem& lmi, double objective_bound) {
  LmiProblem phase1;
  for (const VariableBlock& v : lmi.variables()) {
    switch (v.shape) {
      case VariableShape::Scalar:
        phase1.AddScalar(v.name);
        break;
      case VariableShape::Symmetric:
        phase1.AddSymmetric(v.name, v.rows);
        break;
      case VariableShape::Full:
        phase1.AddFull(v.name, v.rows, v.cols);
        break;
    }
  }
  phase1.AddScalar("phase1_shift");
  const int s = lmi.num_variables();
  for (LmiBlock block : lmi.blocks()) {
    LmiTerm shift{s, {}};
    for (int i = 0; i < block.size; ++i) shift.entries.push_back({i, i, -1.0});
    block.terms.push_back(std::move(shift));
    phase1.AddBlock(std::move(block));
  }
  const Eigen::VectorXd c = lmi.objective();
  LmiBlock bound{"objective_bound", 1, false, {{0, 0, -objective_bound}}, {}};
  for (int j = 0; j < c.size(); ++j) {
    if (c(j) != 0.0) bound.terms.push_back({j, {{0, 0, c(j)}}});
  }
  if (!bound.terms.empty()) phase1.AddBlock(std::move(bound));
  phase1.SetObjective("phase1_shift");
  return phase1;
}

// Why `lmi` and `options` cannot be solved, or empty when they can.
std::string invalid_input(const LmiProblem& lmi, const SolverOptions& options) {
  if (lmi.num_variables() == 0 || lmi.blocks().empty()) {
    return "the LMI problem has no variables or no blocks";
  }
  if (!(options.margin >= 0.0) || !(options.tolerance > 0.0) ||
      !(options.barrier_reduction > 1.0) || options.max_iterations < 1) {
    return "SolverOptions: need margin >= 0, tolerance > 0, barrier_reduction > 1, "
           "max_iterations >= 1";
  }
  return "";
}

// An initialized Ipopt set up for centering, or null when its initialization fails.
Ipopt::SmartPtr<Ipopt::IpoptApplication> centering_ipopt(const SolverOptions& options) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> ipopt =
      new Ipopt::IpoptApplication(options.print_level >= 2, false);
  Ipopt::SmartPtr<Ipopt::OptionsList> ipopt_options = ipopt->Options();
  ipopt_options->SetIntegerValue(
      "print_level", options.print_level >= 2 ? std::min(12, options.print_level + 1) : 0);
  ipopt_options->SetStringValue("sb", "yes");
  ipopt_options->SetStringValue("hessian_approximation", "exact");
  ipopt_options->SetStringValue("nlp_scaling_method", "none");
  ipopt_options->SetStringValue("linear_solver", "mumps");
  // One linear solve per Newton step unless the residual asks for refinement: each MUMPS call
  // has a fixed overhead comparable to factoring a small Hessian.
  ipopt_options->SetIntegerValue("min_refinement_steps", 0);
  ipopt_options->SetStringValue("fast_step_computation", "yes");
  // Second-order corrections repair constraint violation; centering has no constraints, and a
  // rejected trial point is one outside the domain, for which a shorter step is the remedy.
  ipopt_options->SetIntegerValue("max_soc", 0);
  // Ipopt's default (1000 %) makes MUMPS allocate and touch ten times the workspace it
  // estimates on every factorization; on small Hessians that costs more than the Newton steps
  // (30 % of the 2-vertex arm solve). With 5 %, a factorization that needs more is retried by
  // Ipopt with the percentage doubled (MUMPS INFO(1) = -8/-9), so nothing fails for it.
  ipopt_options->SetIntegerValue("mumps_mem_percent", 5);
  // Centering ends on the Newton decrement (CenteringNlp); Ipopt's own test is a backstop.
  ipopt_options->SetNumericValue("tol", 1e-14);
  ipopt_options->SetNumericValue("acceptable_tol", 1e-14);
  ipopt_options->SetNumericValue("dual_inf_tol", 1e10);
  // Initialize("") skips ./ipopt.opt: results must not depend on the working directory.
  if (ipopt->Initialize("") != Ipopt::Solve_Succeeded) {
    return Ipopt::SmartPtr<Ipopt::IpoptApplication>();
  }
  return ipopt;
}

// The shift s₀ that makes x₀ strictly feasible for phase 1: one more than the largest
// eigenvalue of any block F_k(x₀) (with the margin on the strict ones).
double phase1_start_shift(const LmiProblem& lmi, const Eigen::VectorXd& x0, double margin) {
  double s0 = 0.0;
  for (const LmiBlock& block : lmi.blocks()) {
    Eigen::MatrixXd F = block.Evaluate(x0);
    if (block.strict) F.diagonal().array() += margin;
    s0 = std::max(s0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(F).eigenvalues().maxCoeff());
  }
  return s0 + 1.0;
}

// Why phase 1 proves (or nearly proves) `lmi` infeasible, from its last central point.
std::string infeasibility_reason(const PathOutcome& first, int s_index, double bound,
                                 double margin) {
  const double lower = first.x(s_index) - first.gap;
  std::ostringstream reason;
  reason.precision(6);
  reason << "no x satisfies every block with margin " << margin << " (and objective <= " << bound
         << "): the smallest shift s with F_k(x) <= (s - "
         << "margin) I is " << first.x(s_index);
  if (lower > 0.0) {
    reason << ", and the barrier dual certificate proves s >= " << lower << " > 0";
  } else {
    reason << " >= 0 within the solver tolerance (not strictly feasible)";
  }
  return reason.str();
}

// The end of phase 1: a strictly feasible point of the LMI, or (x empty) the status and
// reason why none was found.
struct FeasiblePoint {
  Eigen::VectorXd x;
  SolverStatus status = SolverStatus::NumericalFailure;
  std::string reason;
};

// Phase 1 from the initial point hint with a shift that makes it strictly feasible; records
// the phase-1 iterations and the shift reached in `summary`.
FeasiblePoint find_feasible_point(Ipopt::IpoptApplication& ipopt, const LmiProblem& lmi,
                                  const SolverOptions& options, Budget& budget,
                                  SolverSummary& summary) {
  const Eigen::VectorXd x0 = lmi.initial_point();
  const double s0 = phase1_start_shift(lmi, x0, options.margin);
  const double c0 = lmi.objective().dot(x0);
  const int s_index = lmi.num_variables();
  Eigen::VectorXd z(lmi.num_variables() + 1);
  z << x0, s0;
  // Stop at the first point that is strictly feasible with some room (s < −10⁻³·s0), or at a
  // central point that is feasible or proves infeasibility.
  EarlyStop early;
  early.index = s_index;
  early.threshold = -1e-3 * s0;
  early.stop = [&](const Eigen::VectorXd& point, double gap) {
    return point(s_index) < 0.0 || point(s_index) - gap > 0.0;
  };
  // The objective bound starts small (a far bound makes the centering walk the objective out
  // along its recession direction, one Newton step per doubling) and grows by 10×, 100×, 1000×, ...
  // while it is what keeps phase 1 from finding a feasible point.
  const double start_bound =
      std::max({10.0, 10.0 * std::abs(c0), c0 + std::max(1.0, std::abs(c0))});
  double bound = std::min(start_bound, std::max(options.objective_bound, c0 + 1.0));
  double growth = 1.0;  // 10, 100, 1000, ... : few restarts near the optimum, few to the limit
  for (;;) {
    const LmiProblem phase1 = phase1_problem(lmi, bound);
    const PathOutcome first =
        follow_central_path(ipopt, phase1, options, z, budget, "phase 1", early);
    summary.phase1_iterations = budget.iterations;
    if (first.x.size() == 0) return {Eigen::VectorXd(), first.status, first.reason};
    summary.phase1_shift = first.x(s_index);
    if (first.x(s_index) < 0.0) return {first.x.head(lmi.num_variables()), first.status, ""};
    if (first.status != SolverStatus::Optimal && first.status != SolverStatus::Unbounded) {
      return {Eigen::VectorXd(), first.status,
              "phase 1 (feasibility) did not finish: " + first.reason};
    }
    const double objective = lmi.objective().dot(first.x.head(lmi.num_variables()));
    if (bound < options.objective_bound && objective > 0.1 * bound) {
      growth *= 10.0;
      bound = std::min(options.objective_bound, growth * bound);
      z = first.x;
      continue;
    }
    return {Eigen::VectorXd(), SolverStatus::Infeasible,
            infeasibility_reason(first, s_index, bound, options.margin)};
  }
}

}  // namespace

std::string to_string(SolverStatus status) {
  switch (status) {
    case SolverStatus::Optimal:
      return "optimal";
    case SolverStatus::Infeasible:
      return "infeasible";
    case SolverStatus::Unbounded:
      return "unbounded";
    case SolverStatus::IterationLimit:
      return "iteration_limit";
    case SolverStatus::TimeLimit:
      return "time_limit";
    case SolverStatus::NumericalFailure:
      return "numerical_failure";
    case SolverStatus::InvalidProblem:
      return "invalid_problem";
  }
  return "unknown";
}

std::string SolverSummary::BriefReport() const {
  std::ostringstream out;
  out << "LMI solve: " << to_string(status) << ", objective " << objective << ", " << iterations
      << " Ipopt iterations in " << centerings << " centerings, " << seconds << " s";
  return out.str();
}

std::string SolverSummary::FullReport() const {
  std::ostringstream out;
  out.precision(12);
  out << "LMI solver summary (log-det barrier path following, Ipopt centering)\n"
      << "  status            " << to_string(status) << "\n"
      << "  reason            " << reason << "\n"
      << "  variables         " << num_variables << "\n"
      << "  blocks            " << num_blocks << " (barrier degree " << barrier_degree << ")\n"
      << "  objective         " << objective << "\n"
      << "  gap bound         " << gap_bound << "\n"
      << "  dual residual     " << dual_residual << "\n"
      << "  barrier weight    " << barrier_weight << "\n"
      << "  phase-1 shift     " << phase1_shift << "\n"
      << "  iterations        " << iterations << " (phase 1: " << phase1_iterations << ")\n"
      << "  centerings        " << centerings << "\n"
      << "  seconds           " << seconds << "\n";
  return out.str();
}

LmiSolution solve_lmi(const LmiProblem& lmi, const SolverOptions& options) {
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  Budget budget{options, Clock::now()};
  LmiSolution solution;
  SolverSummary& summary = solution.summary;
  summary.num_variables = lmi.num_variables();
  summary.num_blocks = static_cast<int>(lmi.blocks().size());
  for (const LmiBlock& block : lmi.blocks()) summary.barrier_degree += block.size;
  summary.objective = std::numeric_limits<double>::quiet_NaN();
  auto finish = [&](SolverStatus status, std::string reason) {
    summary.status = status;
    summary.reason = std::move(reason);
    summary.iterations = budget.iterations;
    summary.centerings = budget.centerings;
    summary.seconds = budget.elapsed();
    return solution;
  };

  if (std::string invalid = invalid_input(lmi, options); !invalid.empty()) {
    return finish(SolverStatus::InvalidProblem, std::move(invalid));
  }
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> ipopt = centering_ipopt(options);
  if (Ipopt::IsNull(ipopt)) {
    return finish(SolverStatus::NumericalFailure, "Ipopt initialization failed");
  }
  const FeasiblePoint feasible = find_feasible_point(*ipopt, lmi, options, budget, summary);
  if (feasible.x.size() == 0) return finish(feasible.status, feasible.reason);

  PathOutcome second =
      follow_central_path(*ipopt, lmi, options, feasible.x, budget, "phase 2", EarlyStop{});
  solution.x = second.x;
  summary.objective = lmi.objective().dot(second.x);
  summary.gap_bound = second.gap;
  summary.dual_residual = second.residual;
  summary.barrier_weight = second.tau;
  return finish(second.status, second.reason);
}

}  // namespace hinfmc::synthesis
