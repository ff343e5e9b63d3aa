#include "hinfmc/synthesis/formulations.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hinfmc::synthesis {
namespace {

std::string shape(const Eigen::MatrixXd& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

}  // namespace

std::string to_string(Formulation formulation) {
  return formulation == Formulation::Paper ? "paper" : "bounded-real";
}

std::string to_string(ObjectiveKind kind) {
  return kind == ObjectiveKind::Gamma ? "gamma" : "gamma^2";
}

ObjectiveKind objective_kind(Formulation formulation) {
  return formulation == Formulation::Paper ? ObjectiveKind::Gamma : ObjectiveKind::GammaSquared;
}

Eigen::MatrixXd SynthesisProblem::Q_or_identity() const {
  return Q.size() == 0 ? Eigen::MatrixXd::Identity(n(), n()) : Q;
}

std::string validate(const SynthesisProblem& problem) {
  const int n = problem.n();
  if (n < 1 || problem.p() < 1) return "C is " + shape(problem.C) + ": expected p x n, p, n >= 1";
  if (!problem.C.allFinite()) return "C has non-finite entries";
  if (problem.A.empty()) return "A: no vertices given, expected at least one n x n matrix";
  for (size_t i = 0; i < problem.A.size(); ++i) {
    const Eigen::MatrixXd& A = problem.A[i];
    if (A.rows() != n || A.cols() != n) {
      return "A[" + std::to_string(i) + "] is " + shape(A) + ", expected " + std::to_string(n) +
             "x" + std::to_string(n) + " (the number of columns of C)";
    }
    if (!A.allFinite()) return "A[" + std::to_string(i) + "] has non-finite entries";
  }
  if (!(problem.L_f >= 0.0) || !std::isfinite(problem.L_f)) return "L_f must be finite and >= 0";
  if (!(problem.L_phi >= 0.0) || !std::isfinite(problem.L_phi)) {
    return "L_phi must be finite and >= 0";
  }
  if (!(problem.alpha >= 0.0) || !std::isfinite(problem.alpha)) {
    return "alpha must be finite and >= 0";
  }
  if (problem.Q.size() != 0) {
    if (problem.Q.rows() != n || problem.Q.cols() != n) {
      return "Q is " + shape(problem.Q) + ", expected " + std::to_string(n) + "x" +
             std::to_string(n);
    }
    if (!problem.Q.allFinite() ||
        (problem.Q - problem.Q.transpose()).norm() > 1e-12 * problem.Q.norm()) {
      return "Q must be finite and symmetric";
    }
  }
  if (problem.disk) {
    const DiskRegion& disk = *problem.disk;
    if (!(disk.dt > 0.0)) return "disk.dt must be > 0";
    if (!(disk.radius() > 0.0) || !(disk.center() > 0.0)) return "disk r and q must be > 0";
    if (disk.radius() > disk.center()) {
      return "disk r = " + std::to_string(disk.radius()) +
             " exceeds q = " + std::to_string(disk.center()) +
             ": the disk must lie in the left half-plane";
    }
  }
  if (problem.G) {
    if (problem.formulation != Formulation::BoundedReal) {
      return "structure G is supported by the bounded-real formulation only";
    }
    if (problem.G->rows() != n || problem.G->cols() < 1 || !problem.G->allFinite()) {
      return "G is " + shape(*problem.G) + ", expected " + std::to_string(n) + "xk with k >= 1";
    }
  }
  if (problem.kappa && !(*problem.kappa > 0.0)) return "kappa must be > 0";
  if (!(problem.noise_weight > 0.0) || !std::isfinite(problem.noise_weight))
    return "noise_weight must be finite and > 0";
  if (problem.formulation != Formulation::BoundedReal && problem.noise_weight != 1.0)
    return "noise_weight weighs the bounded-real formulation's noise channel only";
  if (problem.formulation != Formulation::Paper && (problem.kappa || problem.P_at_least_identity)) {
    return "P >= I and kappa are normalizations of the paper formulation only";
  }
  return {};
}

LmiProblem build_lmi(const SynthesisProblem& problem) {
  if (const std::string error = validate(problem); !error.empty()) {
    throw std::invalid_argument("SynthesisProblem: " + error);
  }
  const int n = problem.n();
  const int p = problem.p();
  const Eigen::MatrixXd& C = problem.C;
  const Eigen::MatrixXd Q = problem.Q_or_identity();
  const Eigen::MatrixXd In = Eigen::MatrixXd::Identity(n, n);

  LmiProblem lmi;
  const AffineMatrix P = lmi.AddSymmetric("P", n);
  std::vector<AffineMatrix> Y;
  for (size_t i = 0; i < problem.A.size(); ++i) {
    Y.push_back(lmi.AddFull("Y" + std::to_string(i), n, p));
    lmi.SetInitialValue("Y" + std::to_string(i), Eigen::MatrixXd::Zero(n, p));
  }
  lmi.SetInitialValue("P", In);

  // Ω_i = A_iᵀP + PA_i + CᵀY_iᵀ + Y_iC, the Lyapunov derivative of the error dynamics.
  auto Omega = [&](size_t i) {
    const Eigen::MatrixXd& A = problem.A[i];
    return A.transpose() * P + P * A + C.transpose() * Y[i].transpose() + Y[i] * C;
  };

  if (problem.formulation == Formulation::BoundedReal && problem.L_f == 0) {
    // A linear system (L_f = 0: Φ is constant and leaves the error dynamics): no Lipschitz
    // channel and no S-procedure multiplier. Kept in, the channel's block [PG; −εI] has no
    // interior point at any finite ε once its L_f²ε term is gone (phase 1 cannot centre).
    const AffineMatrix mu = lmi.AddScalar("mu");
    lmi.SetInitialValue("mu", Eigen::MatrixXd::Ones(1, 1));
    lmi.SetObjective("mu");
    for (size_t i = 0; i < problem.A.size(); ++i) {
      const AffineMatrix top_left =
          Omega(i) + AffineMatrix::Constant(Q) + (2.0 * problem.alpha) * P;
      const AffineMatrix noise_column = problem.noise_weight * Y[i];
      lmi.AddBlock("bounded_real[" + std::to_string(i) + "]",
                   block_matrix({
                       {top_left, P, noise_column},
                       {P, -mu.TimesIdentity(n), AffineMatrix::Zero(n, p)},
                       {noise_column.transpose(), AffineMatrix::Zero(p, n), -mu.TimesIdentity(p)},
                   }),
                   true);
    }
  } else if (problem.formulation == Formulation::BoundedReal) {
    const AffineMatrix epsilon = lmi.AddScalar("epsilon");
    const AffineMatrix mu = lmi.AddScalar("mu");
    lmi.SetInitialValue("epsilon", Eigen::MatrixXd::Ones(1, 1));
    lmi.SetInitialValue("mu", Eigen::MatrixXd::Ones(1, 1));
    lmi.SetObjective("mu");
    const Eigen::MatrixXd G = problem.G.value_or(In);
    const int k = static_cast<int>(G.cols());
    for (size_t i = 0; i < problem.A.size(); ++i) {
      const AffineMatrix top_left = Omega(i) +
                                    (problem.L_f * problem.L_f) * epsilon.TimesIdentity(n) +
                                    AffineMatrix::Constant(Q) + (2.0 * problem.alpha) * P;
      const AffineMatrix PG = P * G;
      const AffineMatrix noise_column = problem.noise_weight * Y[i];
      lmi.AddBlock(
          "bounded_real[" + std::to_string(i) + "]",
          block_matrix({
              {top_left, PG, P, noise_column},
              {PG.transpose(), -epsilon.TimesIdentity(k), AffineMatrix::Zero(k, n),
               AffineMatrix::Zero(k, p)},
              {P, AffineMatrix::Zero(n, k), -mu.TimesIdentity(n), AffineMatrix::Zero(n, p)},
              {noise_column.transpose(), AffineMatrix::Zero(p, k), AffineMatrix::Zero(p, n),
               -mu.TimesIdentity(p)},
          }),
          true);
    }
  } else {
    const AffineMatrix R = lmi.AddSymmetric("R", n);
    const AffineMatrix gamma = lmi.AddScalar("gamma");
    lmi.SetInitialValue("R", In);
    lmi.SetInitialValue("gamma", Eigen::MatrixXd::Ones(1, 1));
    lmi.SetObjective("gamma");
    for (size_t i = 0; i < problem.A.size(); ++i) {
      const AffineMatrix top_left = Omega(i) + AffineMatrix::Constant(Q) +
                                    (problem.L_phi * problem.L_phi) * R +
                                    (problem.L_f * problem.L_f) * P + (2.0 * problem.alpha) * P;
      lmi.AddBlock("paper[" + std::to_string(i) + "]",
                   block_matrix({
                       {top_left, P, P},
                       {P, -R, AffineMatrix::Zero(n, n)},
                       {P, AffineMatrix::Zero(n, n), -gamma.TimesIdentity(n)},
                   }),
                   true);
    }
    if (problem.P_at_least_identity) {
      lmi.AddBlock("P_normalization", AffineMatrix::Identity(n) - P, false);
    }
    if (problem.kappa) {
      const double kappa = *problem.kappa;
      for (size_t i = 0; i < problem.A.size(); ++i) {
        lmi.AddBlock("gain_bound[" + std::to_string(i) + "]",
                     block_matrix({
                         {AffineMatrix::Constant(-kappa * In), -Y[i]},
                         {-Y[i].transpose(),
                          AffineMatrix::Constant(-kappa * Eigen::MatrixXd::Identity(p, p))},
                     }),
                     false);
      }
    }
  }

  if (problem.disk) {
    const double r = problem.disk->radius();
    const double q = problem.disk->center();
    for (size_t i = 0; i < problem.A.size(); ++i) {
      const AffineMatrix PAYC = P * problem.A[i] + Y[i] * C;  // P(A_i − L_iC)
      const AffineMatrix off_diagonal = q * P + PAYC;
      lmi.AddBlock("disk[" + std::to_string(i) + "]",
                   block_matrix({{-r * P, off_diagonal.transpose()}, {off_diagonal, -r * P}}),
                   true);
    }
  }
  lmi.AddBlock("P_positive", -P, true);
  return lmi;
}

}  // namespace hinfmc::synthesis
