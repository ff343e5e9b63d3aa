#include "hinfmc/synthesis/synthesize.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace hinfmc::synthesis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double spectral_norm(const Eigen::MatrixXd& M) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues()(0);
}

bool full_column_rank(const Eigen::MatrixXd& C) {
  if (C.rows() < C.cols()) return false;
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(C).singularValues();
  return s(s.size() - 1) > 1e-10 * s(0);
}

// Step 2 of the algorithm: certified points of LMI (21) with P = R = I and γ → 0.
std::optional<UnboundednessEvidence> prove_paper_unbounded(const SynthesisProblem& problem,
                                                           const LmiProblem& lmi, double margin) {
  const int n = problem.n();
  const Eigen::MatrixXd& C = problem.C;
  const Eigen::MatrixXd In = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd C_left_inverse_T =
      (C.transpose() * C).ldlt().solve(C.transpose());  // (CᵀC)⁻¹Cᵀ, n×p
  const double lambda_Q = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(problem.Q_or_identity())
                              .eigenvalues()
                              .maxCoeff();
  UnboundednessEvidence evidence;
  for (double gamma = 1e-1; gamma >= 1e-4 && gamma > 1e3 * margin; gamma /= 10.0) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(lmi.num_variables());
    lmi.Assign("P", In, x);
    lmi.Assign("R", In, x);
    lmi.Assign("gamma", Eigen::MatrixXd::Constant(1, 1, gamma), x);
    double max_gain = 0.0;
    for (size_t i = 0; i < problem.A.size(); ++i) {
      const Eigen::MatrixXd& A = problem.A[i];
      const double lambda_A = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A + A.transpose())
                                  .eigenvalues()
                                  .maxCoeff();
      // Schur complement of the shifted block (F + margin I) with P = R = I, plus slack 1.
      const double sigma = lambda_A + lambda_Q + problem.L_phi * problem.L_phi +
                           problem.L_f * problem.L_f + 2.0 * problem.alpha + margin +
                           1.0 / (1.0 - margin) + 1.0 / (gamma - margin) + 1.0;
      const Eigen::MatrixXd Y = -(sigma / 2.0) * C_left_inverse_T;
      lmi.Assign("Y" + std::to_string(i), Y, x);
      max_gain = std::max(max_gain, spectral_norm(-Y));  // L_i = −P⁻¹Y_i with P = I.
    }
    const Certificate certificate = certify(lmi, x, margin);
    if (!certificate.meets_required_margin) return std::nullopt;
    double max_eigenvalue = -std::numeric_limits<double>::infinity();
    for (const BlockCertificate& b : certificate.blocks) {
      max_eigenvalue = std::max(max_eigenvalue, b.max_eigenvalue);
    }
    evidence.gamma.push_back(gamma);
    evidence.max_gain_norm.push_back(max_gain);
    evidence.max_eigenvalue.push_back(max_eigenvalue);
  }
  if (evidence.gamma.empty()) return std::nullopt;
  return evidence;
}

}  // namespace

const std::vector<Eigen::MatrixXd>& SynthesisResult::gains() const {
  if (!certified()) {
    throw std::logic_error("observer gains are not available: solver status " +
                           to_string(solver.status) + " (" + solver.reason + "), certificate " +
                           (certificate.feasible ? "feasible" : "not feasible"));
  }
  return L_;
}

SynthesisResult synthesize(const SynthesisProblem& problem, const SolverOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SynthesisResult result;
  result.problem = problem;
  result.objective = objective_kind(problem.formulation);
  result.objective_value = kNaN;
  result.gamma = kNaN;
  result.epsilon = kNaN;
  result.solver.objective = kNaN;
  auto refuse = [&](SolverStatus status, std::string reason) {
    result.solver.status = status;
    result.solver.reason = std::move(reason);
    result.solver.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.certificate.min_eigenvalue_P = kNaN;
    return result;
  };

  if (const std::string error = validate(problem); !error.empty()) {
    return refuse(SolverStatus::InvalidProblem, "SynthesisProblem: " + error);
  }
  result.lmi = build_lmi(problem);
  result.solver.num_variables = result.lmi.num_variables();
  result.solver.num_blocks = static_cast<int>(result.lmi.blocks().size());

  const bool normalized = problem.P_at_least_identity && problem.kappa.has_value();
  if (problem.formulation == Formulation::Paper && !problem.disk && !normalized) {
    if (!problem.kappa && full_column_rank(problem.C)) {
      result.unboundedness = prove_paper_unbounded(problem, result.lmi, options.margin);
    }
    if (result.unboundedness) {
      const UnboundednessEvidence& e = *result.unboundedness;
      std::ostringstream reason;
      reason.precision(3);
      reason << "LMI (21) as printed is unbounded below: C has full column rank, so with "
                "P = R = I and Y_i = -(sigma/2)(C^T C)^-1 C^T it is feasible for every gamma > 0 "
                "(certified by eigenvalues at gamma = "
             << e.gamma.front() << " ... " << e.gamma.back() << ", where max ||L_i|| grows from "
             << e.max_gain_norm.front() << " to " << e.max_gain_norm.back()
             << "); solve it with P >= I and kappa, or with the disk region";
      return refuse(SolverStatus::Unbounded, reason.str());
    }
    return refuse(
        SolverStatus::InvalidProblem,
        "formulation 'paper' without the disk region needs both P >= I and kappa: "
        "LMI (21) is then unbounded below in general (DESIGN.md section 2a), and for "
        "this input (" +
            std::string(problem.kappa ? "kappa without P >= I" : "C without full column rank") +
            ") unboundedness is not proven, so it is not solved");
  }

  const LmiSolution solution = solve_lmi(result.lmi, options);
  result.solver = solution.summary;
  result.certificate = certify(result.lmi, solution.x, options.margin);
  if (solution.x.size() == 0) return result;

  const Eigen::VectorXd& x = solution.x;
  result.P = result.lmi.Value("P", x);
  for (size_t i = 0; i < problem.A.size(); ++i) {
    result.Y.push_back(result.lmi.Value("Y" + std::to_string(i), x));
  }
  if (problem.formulation == Formulation::BoundedReal) {
    // No multiplier for a linear system (L_f = 0: the Lipschitz channel is left out).
    result.epsilon = result.lmi.HasVariable("epsilon") ? result.lmi.Value("epsilon", x)(0, 0) : 0.0;
    result.objective_value = result.lmi.Value("mu", x)(0, 0);
    result.gamma = std::sqrt(result.objective_value);
  } else {
    result.R = result.lmi.Value("R", x);
    result.objective_value = result.lmi.Value("gamma", x)(0, 0);
    result.gamma = result.objective_value;
  }
  if (!result.certified()) return result;

  const Eigen::LLT<Eigen::MatrixXd> P_factor(result.P);
  for (const Eigen::MatrixXd& Y : result.Y) result.L_.push_back(-P_factor.solve(Y));

  const double margin = options.margin;
  if (result.certificate.min_eigenvalue_P < 100.0 * std::max(margin, 1e-12)) {
    result.notes.push_back(
        "lambda_min(P) = " + std::to_string(result.certificate.min_eigenvalue_P) +
        " sits at the margin: the infimum is approached only as P -> 0 with gains ~ 1/margin "
        "(the x_hat = y limit of DESIGN.md section 2b); add the disk region to bound the gains");
  }
  for (const BlockCertificate& b : result.certificate.blocks) {
    if (!b.strict && b.margin < 1e-6 * std::max(1.0, problem.kappa.value_or(1.0))) {
      result.notes.push_back("normalization block " + b.name +
                             " is active at the optimum (max eigenvalue " +
                             std::to_string(b.max_eigenvalue) + ")");
    }
  }
  return result;
}

}  // namespace hinfmc::synthesis
