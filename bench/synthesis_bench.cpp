// LMI solve times: the Ipopt log-det barrier solver (solve_lmi) next to CSDP (linked library,
// default parameters: relative gap 1e-8) on the same instance, exported through write_sdpa.
// Both are wall times of the solve alone (the LmiProblem and the CSDP input are built outside
// the timing). Counters: both medians, the median ratio of back-to-back pairs, Ipopt's
// iterations, and, for both solvers, the relative difference from CSDP run with 1e-10
// tolerances (the accuracy each reached).
//
// Instances: the 2-vertex arm stand-in (4 states, C = I, bounded-real, disk dt = 0.01) and a
// 16-vertex 8-state random polytope (A_i = A0 + 0.2Δ_i, A0 shifted to rightmost eigenvalue
// −0.5, C = first 4 states, L_f = 0.2, bounded-real, no disk).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "hinfmc/statistics/statistics.hpp"
#include "hinfmc/synthesis/formulations.hpp"
#include "hinfmc/synthesis/ipopt_lmi_solver.hpp"
#include "tests/support/csdp_reference.hpp"
#include "tests/support/instances.hpp"

namespace hinfmc::synthesis {
namespace {

// Equal accuracy: our relative gap tolerance is set to CSDP's default (its objtol/gaptol 1e-8);
// both solvers' errors against a 1e-10 CSDP solve are reported next to the times.
constexpr double kCsdpDefaultGap = 1e-8;

LmiProblem arm_instance() {
  SynthesisProblem problem;
  problem.A = testing::arm_vertices();
  problem.C = testing::output_matrix(4, true);
  problem.L_f = 1.289;
  problem.disk = DiskRegion{0.01, {}, {}};
  return build_lmi(problem);
}

LmiProblem random_instance() {
  SynthesisProblem problem;
  problem.A = testing::random_vertices(7, 8, 16, -0.5, 0.2);
  problem.C = testing::output_matrix(8, false);
  problem.L_f = 0.2;
  return build_lmi(problem);
}

// Each iteration solves the instance with Ipopt and then with CSDP, back to back, `pairs`
// times; the ratio of a pair is taken within the pair, and the counters are medians over the
// pairs. On this shared machine a solver's time moves by 40 % over minutes (CSDP's arm solve
// measured 5.5–9.4 ms in separate runs), so times taken in separate benchmarks a minute apart
// compare the neighbours' load as much as the solvers.
void BM_IpoptVsCsdp(benchmark::State& state) {
  const bool arm = state.range(0) == 0;
  const LmiProblem lmi = arm ? arm_instance() : random_instance();
  const int pairs = arm ? 15 : 1;
  SolverOptions options;
  options.tolerance = kCsdpDefaultGap;
  options.acceptable_tolerance = kCsdpDefaultGap;  // No fallback to a looser gap.
  testing::ScratchDirectory scratch;               // No param.csdp: CSDP defaults.
  const std::filesystem::path sdpa = scratch.path() / "problem.dat-s";
  testing::write_sdpa_file(lmi, options.margin, sdpa);
  testing::WorkingDirectory cd(scratch.path());
  std::vector<double> ipopt_ms, csdp_ms, ratios;
  LmiSolution solution;
  testing::CsdpResult csdp;
  for (auto _ : state) {
    for (int pair = 0; pair < pairs; ++pair) {
      const auto start = std::chrono::steady_clock::now();
      solution = solve_lmi(lmi, options);
      const double ipopt_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      csdp = testing::solve_sdpa_file_with_csdp(sdpa);
      if (solution.summary.status != SolverStatus::Optimal || csdp.code != 0) break;
      ipopt_ms.push_back(1e3 * ipopt_seconds);
      csdp_ms.push_back(1e3 * csdp.seconds);
      ratios.push_back(ipopt_seconds / csdp.seconds);
    }
  }
  if (solution.summary.status != SolverStatus::Optimal || csdp.code != 0) {
    state.SkipWithError(
        ("Ipopt: " + solution.summary.reason + "; CSDP code " + std::to_string(csdp.code)).c_str());
    return;
  }
  const testing::CsdpResult tight = testing::solve_with_csdp(lmi, options.margin, true);
  auto relative_error = [&](double objective) {
    return std::abs(objective - tight.objective) / std::abs(tight.objective);
  };
  state.counters["ipopt_ms"] = statistics::summarize(ipopt_ms).median;
  state.counters["csdp_ms"] = statistics::summarize(csdp_ms).median;
  state.counters["ratio"] = statistics::summarize(ratios).median;
  state.counters["ipopt_iterations"] = solution.summary.iterations;
  state.counters["ipopt_rel_error"] = relative_error(solution.summary.objective);
  state.counters["csdp_rel_error"] = relative_error(csdp.objective);
  state.SetLabel(arm ? "2-vertex arm" : "16-vertex 8-state random");
}
BENCHMARK(BM_IpoptVsCsdp)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace hinfmc::synthesis
