#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <thread>

#include "hinfmc/synthesis/json.hpp"
#include "hinfmc/synthesis/sdpa.hpp"
#include "hinfmc/synthesis/synthesize.hpp"
#include "tests/support/csdp_reference.hpp"
#include "tests/support/instances.hpp"

namespace hinfmc::synthesis {
namespace {

SynthesisProblem arm_problem(bool disk) {
  SynthesisProblem problem;
  problem.A = testing::arm_vertices();
  problem.C = testing::output_matrix(4, true);
  problem.L_f = 1.289;
  problem.L_phi = 0.09;
  if (disk) problem.disk = DiskRegion{0.01, {}, {}};
  return problem;
}

SynthesisProblem paper_problem(std::optional<double> kappa, bool P_at_least_identity) {
  SynthesisProblem problem = arm_problem(false);
  problem.formulation = Formulation::Paper;
  problem.kappa = kappa;
  problem.P_at_least_identity = P_at_least_identity;
  return problem;
}

// Y_i = −P L_i: the closed-loop Lyapunov derivative built from the recovered gains equals the
// LMI's Ω_i = A_iᵀP + PA_i + CᵀY_iᵀ + Y_iC, for the certified solution.
TEST(Synthesis, SignConventionYEqualsMinusPL) {
  SynthesisProblem problem = arm_problem(true);
  problem.C = testing::output_matrix(4, false);
  problem.L_f = 0.3;
  const SynthesisResult result = synthesize(problem);
  ASSERT_TRUE(result.certified()) << result.solver.FullReport();
  const Eigen::MatrixXd& P = result.P;
  for (size_t i = 0; i < problem.A.size(); ++i) {
    const Eigen::MatrixXd& A = problem.A[i];
    const Eigen::MatrixXd& L = result.gains()[i];
    const Eigen::MatrixXd& Y = result.Y[i];
    const Eigen::MatrixXd closed_loop = P * (A - L * problem.C);
    const Eigen::MatrixXd Omega =
        A.transpose() * P + P * A + problem.C.transpose() * Y.transpose() + Y * problem.C;
    const double scale = Omega.cwiseAbs().maxCoeff();
    EXPECT_LT((closed_loop + closed_loop.transpose() - Omega).cwiseAbs().maxCoeff(), 1e-9 * scale);
    EXPECT_LT((P * L + Y).cwiseAbs().maxCoeff(), 1e-9 * Y.cwiseAbs().maxCoeff());
    // The error dynamics are stable at every vertex (Lyapunov with the common P).
    const auto eigenvalues = Eigen::EigenSolver<Eigen::MatrixXd>(A - L * problem.C).eigenvalues();
    EXPECT_LT(eigenvalues.real().maxCoeff(), 0.0);
  }
}

// Disk region: every eigenvalue of the Euler error map I + dt(A_i − L_iC) lies in the unit disk.
TEST(Synthesis, DiskGivesEulerStableGains) {
  for (bool full_state : {true, false}) {
    SynthesisProblem problem = arm_problem(true);
    problem.C = testing::output_matrix(4, full_state);
    if (!full_state) problem.L_f = 0.3;
    const SynthesisResult result = synthesize(problem);
    ASSERT_TRUE(result.certified()) << result.solver.FullReport();
    const double dt = problem.disk->dt;
    for (size_t i = 0; i < problem.A.size(); ++i) {
      const Eigen::MatrixXd E =
          Eigen::MatrixXd::Identity(4, 4) + dt * (problem.A[i] - result.gains()[i] * problem.C);
      const auto eigenvalues = Eigen::EigenSolver<Eigen::MatrixXd>(E).eigenvalues();
      for (Eigen::Index k = 0; k < eigenvalues.size(); ++k) {
        EXPECT_LT(std::abs(eigenvalues(k)), 1.0) << "vertex " << i;
      }
    }
  }
}

TEST(Synthesis, UnnormalizedPaperProblemIsUnboundedWithEvidence) {
  const SynthesisResult result = synthesize(paper_problem(std::nullopt, false));
  EXPECT_EQ(result.solver.status, SolverStatus::Unbounded);
  EXPECT_NE(result.solver.reason.find("unbounded"), std::string::npos);
  EXPECT_FALSE(result.certified());
  EXPECT_THROW(result.gains(), std::logic_error);
  ASSERT_TRUE(result.unboundedness.has_value());
  const UnboundednessEvidence& e = *result.unboundedness;
  ASSERT_GE(e.gamma.size(), 3u);
  for (size_t k = 1; k < e.gamma.size(); ++k) {
    EXPECT_LT(e.gamma[k], e.gamma[k - 1]);
    EXPECT_GT(e.max_gain_norm[k], e.max_gain_norm[k - 1]);
    EXPECT_LT(e.max_eigenvalue[k], 0.0);
  }
  // P >= I alone does not help: the same points satisfy it.
  EXPECT_EQ(synthesize(paper_problem(std::nullopt, true)).solver.status, SolverStatus::Unbounded);
  // Rank-deficient C without normalization: not proven, refused.
  SynthesisProblem angles = paper_problem(std::nullopt, false);
  angles.C = testing::output_matrix(4, false);
  EXPECT_EQ(synthesize(angles).solver.status, SolverStatus::InvalidProblem);
}

// CSDP agrees: on the unnormalized export it drives gamma to (nearly) zero with huge gains.
TEST(Synthesis, CsdpOnUnnormalizedPaperExportFindsNoPositiveOptimum) {
  const SolverOptions options;
  const LmiProblem lmi = build_lmi(paper_problem(std::nullopt, false));
  const testing::CsdpResult csdp = testing::solve_with_csdp(lmi, options.margin);
  const SynthesisResult normalized = synthesize(paper_problem(100.0, true));
  ASSERT_TRUE(normalized.certified());
  EXPECT_LT(csdp.objective, 1e-3 * normalized.gamma) << "CSDP code " << csdp.code;
  const Eigen::MatrixXd P = lmi.Value("P", csdp.y);
  double csdp_gain = 0.0;
  double normalized_gain = 0.0;
  for (size_t i = 0; i < 2; ++i) {
    const Eigen::MatrixXd L = -P.llt().solve(lmi.Value("Y" + std::to_string(i), csdp.y));
    csdp_gain = std::max(csdp_gain, L.norm());
    normalized_gain = std::max(normalized_gain, normalized.gains()[i].norm());
  }
  std::cout << "CSDP on the unnormalized paper LMI: code " << csdp.code << ", gamma "
            << csdp.objective << ", max ||L_i||_F " << csdp_gain << " (normalized: gamma "
            << normalized.gamma << ", max ||L_i||_F " << normalized_gain << ")\n";
  EXPECT_GT(csdp_gain, 100.0 * normalized_gain);
}

TEST(Synthesis, NormalizedPaperGammaGrowsAsKappaShrinks) {
  double previous_gamma = 0.0;
  for (double kappa : {1000.0, 300.0, 100.0, 30.0, 10.0}) {
    const SynthesisResult result = synthesize(paper_problem(kappa, true));
    ASSERT_TRUE(result.certified()) << "kappa " << kappa << ": " << result.solver.FullReport();
    EXPECT_GT(result.gamma, previous_gamma) << "kappa " << kappa;
    for (const Eigen::MatrixXd& Y : result.Y) {
      EXPECT_LE(Eigen::JacobiSVD<Eigen::MatrixXd>(Y).singularValues()(0), kappa * (1 + 1e-9));
    }
    EXPECT_GE(result.certificate.min_eigenvalue_P, 1.0 - 1e-9);
    previous_gamma = result.gamma;
  }
}

TEST(Synthesis, InfeasibleInstancesAreReportedWithTheReason) {
  // Paper with P >= I and ‖Y‖ <= 10: with L_f = 50 the (1,1) block holds L_f²P ⪰ 2500 I,
  // which no bounded Y C can cancel.
  SynthesisProblem paper = paper_problem(10.0, true);
  paper.L_f = 50.0;
  const SynthesisResult a = synthesize(paper);
  EXPECT_EQ(a.solver.status, SolverStatus::Infeasible) << a.solver.FullReport();
  EXPECT_NE(a.solver.reason.find("no x satisfies"), std::string::npos);
  EXPECT_FALSE(a.certified());
  EXPECT_THROW(a.gains(), std::logic_error);
  // DESIGN §2c: angles only with the full-row Lipschitz term L_f = 1.289 is infeasible.
  SynthesisProblem angles = arm_problem(false);
  angles.C = testing::output_matrix(4, false);
  const SynthesisResult b = synthesize(angles);
  EXPECT_EQ(b.solver.status, SolverStatus::Infeasible) << b.solver.FullReport();
  EXPECT_NE(b.solver.reason.find("certificate proves"), std::string::npos) << b.solver.reason;
  // CSDP agrees: code 2 is "dual infeasible", and CSDP's dual is the LMI problem.
  const SolverOptions options;
  EXPECT_EQ(testing::solve_with_csdp(a.lmi, options.margin).code, 2);
  EXPECT_EQ(testing::solve_with_csdp(b.lmi, options.margin).code, 2);
}

// L_f = 0 (a linear system) is certified for both measurement sets, as L_f = 0.001 is, and
// its γ is the limit from above: every design certified at L_f > 0 is one at L_f = 0.
TEST(Synthesis, ALinearSystemIsCertifiedAndItsGammaIsTheLimitOfSmallLf) {
  for (const bool full : {true, false}) {
    SynthesisProblem problem = arm_problem(true);
    problem.C = testing::output_matrix(4, full);
    problem.L_f = 0;
    const SynthesisResult linear = synthesize(problem);
    ASSERT_TRUE(linear.certified()) << linear.solver.FullReport();
    EXPECT_EQ(linear.epsilon, 0.0);
    problem.L_f = 1e-3;
    const SynthesisResult small = synthesize(problem);
    ASSERT_TRUE(small.certified()) << small.solver.FullReport();
    EXPECT_LE(linear.gamma, small.gamma * (1 + 1e-6)) << (full ? "C = I" : "angles");
    EXPECT_NEAR(linear.gamma, small.gamma, 0.05 * small.gamma) << (full ? "C = I" : "angles");
  }
}

TEST(Synthesis, MalformedInputIsInvalidProblemNamingTheInput) {
  SynthesisProblem problem = arm_problem(false);
  problem.A[1] = Eigen::MatrixXd::Zero(3, 3);
  const SynthesisResult result = synthesize(problem);
  EXPECT_EQ(result.solver.status, SolverStatus::InvalidProblem);
  EXPECT_NE(result.solver.reason.find("A[1]"), std::string::npos);
}

TEST(Synthesis, FullStateBoundedRealWithoutDiskNotesTheUnattainedInfimum) {
  const SynthesisResult result = synthesize(arm_problem(false));
  ASSERT_TRUE(result.certified());
  EXPECT_NEAR(result.gamma, 1.0, 1e-5);  // The x̂ = y limit: γ → 1.
  ASSERT_FALSE(result.notes.empty());
  EXPECT_NE(result.notes[0].find("margin"), std::string::npos);
}

TEST(Synthesis, JsonCarriesTheProblemTheSolutionAndTheCertificate) {
  SynthesisProblem problem = arm_problem(true);
  problem.C = testing::output_matrix(4, false);
  problem.L_f = 0.3;
  const SynthesisResult result = synthesize(problem);
  ASSERT_TRUE(result.certified());
  const nlohmann::json j = to_json(result);
  EXPECT_EQ(j["formulation"], "bounded-real");
  EXPECT_EQ(j["objective"], "gamma^2");
  EXPECT_DOUBLE_EQ(j["gamma"].get<double>(), result.gamma);
  EXPECT_DOUBLE_EQ(j["dt"].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(j["disk"]["q"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(j["disk"]["r"].get<double>(), 90.0);
  EXPECT_EQ(j["vertices"].size(), 2u);
  EXPECT_EQ(j["vertices"][1]["rho"], nlohmann::json({0.0, 1.0}));
  EXPECT_DOUBLE_EQ(j["vertices"][0]["A"][1][0].get<double>(), problem.A[0](1, 0));  // Row-major.
  EXPECT_EQ(j["C"].size(), 2u);
  EXPECT_EQ(j["C"][0].size(), 4u);
  ASSERT_EQ(j["L"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["L"][1][3][0].get<double>(), result.gains()[1](3, 0));
  EXPECT_TRUE(j["certificate"]["feasible"].get<bool>());
  EXPECT_EQ(j["certificate"]["max_eigenvalues"].size(), result.lmi.blocks().size());
  EXPECT_GT(j["certificate"]["min_eigenvalue_P"].get<double>(), 0.0);
  EXPECT_EQ(j["solver"]["status"], "optimal");
  EXPECT_GT(j["solver"]["iterations"].get<int>(), 0);
  EXPECT_TRUE(j["solver"].contains("seconds"));

  const nlohmann::json unbounded = to_json(synthesize(paper_problem(std::nullopt, false)));
  EXPECT_EQ(unbounded["solver"]["status"], "unbounded");
  EXPECT_TRUE(unbounded["L"].empty());
  EXPECT_TRUE(unbounded["gamma"].is_null());
  EXPECT_EQ(unbounded["objective"], "gamma");
  EXPECT_TRUE(unbounded["disk"].is_null());
}

// The CSDP executable on the exported file reaches the same optimum (SDPA round trip).
TEST(Synthesis, SdpaExportRoundTripThroughTheCsdpBinary) {
  const SolverOptions options;
  const SynthesisResult result = synthesize(arm_problem(true), options);
  ASSERT_TRUE(result.certified());
  testing::ScratchDirectory scratch;
  testing::write_tight_csdp_parameters(scratch.path(), 1);
  testing::write_sdpa_file(result.lmi, options.margin, scratch.path() / "arm.dat-s");
  const std::string command = "cd '" + scratch.path().string() +
                              "' && " HINFMC_CSDP_BINARY " arm.dat-s arm.sol > csdp.log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream log(scratch.path() / "csdp.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  std::smatch match;
  ASSERT_TRUE(std::regex_search(text, match, std::regex("Dual objective value: ([-+0-9.eE]+)")))
      << text;
  const double csdp_objective = std::stod(match[1]);
  EXPECT_NEAR(result.objective_value, csdp_objective, 1e-6 * csdp_objective);
}

// ./ipopt.opt in the working directory must not change a solve.
TEST(IpoptLmiSolver, IgnoresIpoptOptFileInTheWorkingDirectory) {
  const SynthesisResult reference = synthesize(arm_problem(true));
  testing::ScratchDirectory scratch;
  std::ofstream(scratch.path() / "ipopt.opt") << "max_iter 1\nprint_level 12\n";
  testing::WorkingDirectory cd(scratch.path());
  ::testing::internal::CaptureStdout();
  const SynthesisResult result = synthesize(arm_problem(true));
  const std::string output = ::testing::internal::GetCapturedStdout();
  EXPECT_TRUE(result.certified()) << result.solver.FullReport();
  EXPECT_EQ(result.objective_value, reference.objective_value);
  EXPECT_TRUE(output.empty()) << output;
}

// Concurrent solves are serialized (Ipopt + MUMPS would abort otherwise) and give the same
// answer as a sequential one.
TEST(IpoptLmiSolver, ConcurrentSolvesAreSerializedAndIdentical) {
  const SynthesisResult sequential = synthesize(arm_problem(true));
  SynthesisResult a;
  SynthesisResult b;
  std::thread first([&] { a = synthesize(arm_problem(true)); });
  std::thread second([&] { b = synthesize(arm_problem(true)); });
  first.join();
  second.join();
  EXPECT_TRUE(a.certified());
  EXPECT_TRUE(b.certified());
  EXPECT_EQ(a.objective_value, sequential.objective_value);
  EXPECT_EQ(b.objective_value, sequential.objective_value);
}

TEST(IpoptLmiSolver, SummaryReportsNameTheStatus) {
  const SynthesisResult result = synthesize(arm_problem(true));
  EXPECT_NE(result.solver.BriefReport().find("optimal"), std::string::npos);
  EXPECT_NE(result.solver.FullReport().find("gap bound"), std::string::npos);
  EXPECT_LE(result.solver.gap_bound, SolverOptions{}.tolerance * result.objective_value);
}

}  // namespace
}  // namespace hinfmc::synthesis
