// The optimal objective of every instance agrees with CSDP (an independent interior-point SDP
// solver, through the SDPA export) to 1e-6 relative, and the certificate holds.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hinfmc/synthesis/synthesize.hpp"
#include "tests/support/csdp_reference.hpp"
#include "tests/support/instances.hpp"

namespace hinfmc::synthesis {
namespace {

struct Instance {
  std::string name;
  SynthesisProblem problem;
};

SynthesisProblem random_problem(std::uint64_t seed, int n, int vertices, double rightmost,
                                bool full_state, Formulation formulation, bool disk) {
  SynthesisProblem problem;
  problem.A = testing::random_vertices(seed, n, vertices, rightmost, 0.3);
  problem.C = testing::output_matrix(n, full_state);
  problem.L_f = full_state ? 0.5 : 0.1;
  problem.L_phi = 0.09;
  problem.formulation = formulation;
  // With half the states measured, Euler stability at dt = 0.01 (eigenvalues left of −10)
  // together with the Lipschitz term is infeasible for most random vertices; dt = 0.05
  // (left of −2) is not.
  if (disk) problem.disk = DiskRegion{full_state ? 0.01 : 0.05, {}, {}};
  if (formulation == Formulation::Paper) {
    problem.P_at_least_identity = true;
    problem.kappa = 50.0;
  }
  return problem;
}

std::vector<Instance> instances() {
  std::vector<Instance> list;
  // Random vertices: sizes 2–6, 2–4 vertices, stable and unstable, C = I and half the states,
  // both formulations, with and without the disk.
  std::uint64_t seed = 100;
  for (int n : {2, 4, 6}) {
    for (bool full_state : {true, false}) {
      for (Formulation formulation : {Formulation::BoundedReal, Formulation::Paper}) {
        const bool disk = (seed % 2) == 0;
        const int vertices = 2 + static_cast<int>(seed % 3);
        const double rightmost = (seed % 4) < 2 ? 0.5 : -0.5;
        list.push_back(
            {"random_n" + std::to_string(n) + (full_state ? "_full_" : "_half_") +
                 to_string(formulation) + (disk ? "_disk" : ""),
             random_problem(seed, n, vertices, rightmost, full_state, formulation, disk)});
        ++seed;
      }
    }
  }
  // The same random instances with the disk toggled, on the 4-state size.
  for (bool full_state : {true, false}) {
    for (Formulation formulation : {Formulation::BoundedReal, Formulation::Paper}) {
      const bool disk = !((seed % 2) == 0);
      list.push_back(
          {"random_n4_toggled" + std::to_string(seed),
           random_problem(seed, 4, 3, seed % 2 ? 0.5 : -0.5, full_state, formulation, disk)});
      ++seed;
    }
  }
  // The 2-link arm stand-in.
  for (bool disk : {true, false}) {
    for (Formulation formulation : {Formulation::BoundedReal, Formulation::Paper}) {
      SynthesisProblem problem;
      problem.A = testing::arm_vertices();
      problem.C = testing::output_matrix(4, true);
      problem.L_f = 1.289;
      problem.L_phi = 0.09;
      problem.formulation = formulation;
      if (disk) problem.disk = DiskRegion{0.01, {}, {}};
      if (formulation == Formulation::Paper) {
        problem.P_at_least_identity = true;
        problem.kappa = 100.0;
      }
      list.push_back(
          {std::string("arm_") + to_string(formulation) + (disk ? "_disk" : ""), problem});
    }
  }
  // The arm with angles only and a structured nonlinearity acting on the acceleration rows.
  SynthesisProblem structured;
  structured.A = testing::arm_vertices();
  structured.C = testing::output_matrix(4, false);
  structured.L_f = 1.289;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(4, 2);
  G(1, 0) = 1.0;
  G(3, 1) = 1.0;
  structured.G = G;
  structured.disk = DiskRegion{0.05, {}, {}};
  list.push_back({"arm_angles_structured_disk", structured});
  structured.alpha = 0.1;
  list.push_back({"arm_angles_structured_disk_decay", structured});
  return list;
}

class CsdpAgreement : public ::testing::TestWithParam<Instance> {};

TEST_P(CsdpAgreement, ObjectiveMatchesCsdpAndCertificateHolds) {
  const Instance& instance = GetParam();
  const SolverOptions options;
  const SynthesisResult result = synthesize(instance.problem, options);
  ASSERT_EQ(result.solver.status, SolverStatus::Optimal) << result.solver.FullReport();
  // Well below the iteration limit (400): a solve that needs most of it is one perturbation
  // away from failing (a phase-1 bound growing by 10³ per restart took 335 on
  // random_n6_half_bounded_real_disk; 10×, 100×, ... took 203, and with the second-order
  // predictor 152).
  EXPECT_LT(result.solver.iterations, 200) << result.solver.FullReport();
  RecordProperty("ipopt_iterations", result.solver.iterations);
  EXPECT_TRUE(result.certificate.feasible) << result.certificate.failures;
  EXPECT_TRUE(result.certificate.meets_required_margin);
  EXPECT_GT(result.certificate.min_eigenvalue_P, 0.0);
  for (const BlockCertificate& block : result.certificate.blocks) {
    EXPECT_LT(block.max_eigenvalue, 0.0 + (block.strict ? -options.margin * (1 - 1e-6) : 0.0))
        << block.name;
  }

  const testing::CsdpResult csdp = testing::solve_with_csdp(result.lmi, options.margin);
  ASSERT_TRUE(csdp.code == 0 || csdp.code == 3) << "CSDP code " << csdp.code;
  EXPECT_NEAR(result.objective_value, csdp.objective, 1e-6 * std::abs(csdp.objective))
      << instance.name << ": Ipopt " << result.objective_value << ", CSDP " << csdp.objective;
  EXPECT_NEAR(result.gamma,
              result.objective == ObjectiveKind::GammaSquared ? std::sqrt(result.objective_value)
                                                              : result.objective_value,
              0.0);
}

INSTANTIATE_TEST_SUITE_P(Instances, CsdpAgreement, ::testing::ValuesIn(instances()),
                         [](const ::testing::TestParamInfo<Instance>& test_info) {
                           std::string name = test_info.param.name;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace hinfmc::synthesis
