// Costs of the Simbody arm: one f(x, τ) evaluation, one linearization, a payload change,
// and the bare integration of a 10 s trajectory at Δt = 0.01 s (the reference the
// multibody plant is measured against, issue 4).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hinfmc/sim/arm.hpp"
#include "hinfmc/sim/arm_closed_form.hpp"

namespace {

using hinfmc::sim::Arm;

void BM_ArmDerivative(benchmark::State& state) {
  Arm arm;
  const Eigen::Vector4d x(0.3, 0.1, -0.2, 0.4);
  const Eigen::Vector2d tau(0.5, -0.2);
  for (auto _ : state) benchmark::DoNotOptimize(arm.derivative(x, tau));
}
BENCHMARK(BM_ArmDerivative);

void BM_ClosedFormDerivative(benchmark::State& state) {
  const hinfmc::sim::ClosedFormArm arm(hinfmc::sim::ArmParameters{});
  const Eigen::Vector4d x(0.3, 0.1, -0.2, 0.4);
  const Eigen::Vector2d tau(0.5, -0.2);
  for (auto _ : state) benchmark::DoNotOptimize(arm.derivative(x, tau));
}
BENCHMARK(BM_ClosedFormDerivative);

void BM_ArmLinearize(benchmark::State& state) {
  Arm arm;
  for (auto _ : state) benchmark::DoNotOptimize(arm.linearize(Eigen::Vector2d(0.5, 0.3)));
}
BENCHMARK(BM_ArmLinearize)->Unit(benchmark::kMicrosecond);

void BM_ArmSetPayload(benchmark::State& state) {
  Arm arm;
  double payload = 0.5;
  for (auto _ : state) {
    payload = payload > 1.0 ? 0.5 : payload + 0.01;
    arm.set_payload(payload);
  }
}
BENCHMARK(BM_ArmSetPayload)->Unit(benchmark::kMicrosecond);

/// 1000 sample intervals of a sinusoidally driven arm (the paper-1 input as joint torques),
/// per integrator: arg 0 the Integrator, arg 1 the rk4 steps per sample or, for Simbody's
/// integrators, −log10 of the accuracy. Counter `rel_error`: the largest deviation of the
/// trajectory from RK-Merson at 10⁻¹⁰, relative to the trajectory's largest |x|.
std::vector<Eigen::Vector4d> bare_trajectory(Arm& arm, const hinfmc::sim::SimulationOptions& o) {
  std::vector<Eigen::Vector4d> path;
  arm.start(Eigen::Vector4d::Zero(), o);
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.01 * k;
    path.push_back(arm.advance(Eigen::Vector2d(std::sin(2 * t), std::sin(2 * t)), 0.01));
  }
  return path;
}

void BM_MultibodyIntegration(benchmark::State& state) {
  using hinfmc::sim::Integrator;
  Arm arm;
  hinfmc::sim::SimulationOptions options;
  options.integrator = static_cast<Integrator>(state.range(0));
  if (options.integrator == Integrator::RungeKutta4)
    options.steps_per_sample = static_cast<int>(state.range(1));
  else
    options.accuracy = std::pow(10.0, -static_cast<double>(state.range(1)));
  hinfmc::sim::SimulationOptions reference;
  reference.integrator = Integrator::RungeKuttaMerson;
  reference.accuracy = 1e-10;
  const std::vector<Eigen::Vector4d> tight = bare_trajectory(arm, reference);
  const std::vector<Eigen::Vector4d> path = bare_trajectory(arm, options);
  double worst = 0, scale = 0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    worst = std::max(worst, (path[k] - tight[k]).cwiseAbs().maxCoeff());
    scale = std::max(scale, tight[k].cwiseAbs().maxCoeff());
  }
  for (auto _ : state) benchmark::DoNotOptimize(bare_trajectory(arm, options));
  state.counters["rel_error"] = worst / scale;
  state.counters["evaluations"] = static_cast<double>(arm.realizations());
  state.SetLabel(hinfmc::sim::to_string(options.integrator) +
                 (options.integrator == Integrator::RungeKutta4
                      ? " x" + std::to_string(options.steps_per_sample)
                      : " 1e-" + std::to_string(state.range(1))));
}
BENCHMARK(BM_MultibodyIntegration)
    ->Args({static_cast<int>(hinfmc::sim::Integrator::RungeKutta4), 1})
    ->Args({static_cast<int>(hinfmc::sim::Integrator::RungeKutta4), 2})
    ->Args({static_cast<int>(hinfmc::sim::Integrator::RungeKuttaMerson), 6})
    ->Args({static_cast<int>(hinfmc::sim::Integrator::RungeKuttaMerson), 10})
    ->Args({static_cast<int>(hinfmc::sim::Integrator::RungeKutta3), 6})
    ->Unit(benchmark::kMillisecond);

}  // namespace
