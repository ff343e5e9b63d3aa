// LMI solve times: the Ipopt log-det barrier solver (solve_lmi) next to CSDP (linked library,
// default parameters: relative gap 1e-8) on the same instance, exported through write_sdpa.
// Both are reported as wall time of the solve alone (the LmiProblem and the CSDP input are
// built outside the timing). Counters: objective, Ipopt iterations, and, for both solvers,
// the relative difference from CSDP run with 1e-10 tolerances (the accuracy each reached).
//
// Instances: the 2-vertex arm stand-in (4 states, C = I, bounded-real, disk dt = 0.01) and a
// 16-vertex 8-state random polytope (A_i = A0 + 0.2Δ_i, A0 shifted to rightmost eigenvalue
// −0.5, C = first 4 states, L_f = 0.2, bounded-real, no disk).
#include <benchmark/benchmark.h>

#include <cmath>

#include "synthesis/formulations.hpp"
#include "synthesis/ipopt_lmi_solver.hpp"
#include "tests/synthesis/csdp_reference.hpp"
#include "tests/synthesis/instances.hpp"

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

void ipopt_solve(benchmark::State& state, const LmiProblem& lmi) {
  SolverOptions options;
  options.tolerance = kCsdpDefaultGap;
  LmiSolution solution;
  for (auto _ : state) {
    solution = solve_lmi(lmi, options);
    benchmark::DoNotOptimize(solution.x.data());
  }
  if (solution.summary.status != SolverStatus::Optimal) {
    state.SkipWithError(solution.summary.reason.c_str());
    return;
  }
  const testing::CsdpResult csdp = testing::solve_with_csdp(lmi, options.margin, true);
  state.counters["objective"] = solution.summary.objective;
  state.counters["iterations"] = solution.summary.iterations;
  state.counters["rel_diff_vs_tight_csdp"] =
      std::abs(solution.summary.objective - csdp.objective) / std::abs(csdp.objective);
}

void csdp_solve(benchmark::State& state, const LmiProblem& lmi) {
  const SolverOptions options;
  testing::ScratchDirectory scratch;  // No param.csdp: CSDP defaults.
  testing::write_sdpa_file(lmi, options.margin, scratch.path() / "problem.dat-s");
  testing::WorkingDirectory cd(scratch.path());
  testing::CsdpResult result;
  for (auto _ : state) {
    result = testing::solve_sdpa_file_with_csdp(scratch.path() / "problem.dat-s");
    state.SetIterationTime(result.seconds);
  }
  const testing::CsdpResult tight = testing::solve_with_csdp(lmi, options.margin, true);
  state.counters["objective"] = result.objective;
  state.counters["code"] = result.code;
  state.counters["rel_diff_vs_tight_csdp"] =
      std::abs(result.objective - tight.objective) / std::abs(tight.objective);
}

void BM_IpoptArm(benchmark::State& state) {
  ipopt_solve(state, arm_instance());
}
void BM_CsdpArm(benchmark::State& state) {
  csdp_solve(state, arm_instance());
}
void BM_IpoptRandom16x8(benchmark::State& state) {
  ipopt_solve(state, random_instance());
}
void BM_CsdpRandom16x8(benchmark::State& state) {
  csdp_solve(state, random_instance());
}

BENCHMARK(BM_IpoptArm)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly();
BENCHMARK(BM_CsdpArm)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly();
BENCHMARK(BM_IpoptRandom16x8)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly();
BENCHMARK(BM_CsdpRandom16x8)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly();

}  // namespace
}  // namespace hinfmc::synthesis
