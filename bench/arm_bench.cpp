// Costs of the Simbody arm: one f(x, τ) evaluation, one linearization, a payload change,
// and the bare integration of a 10 s trajectory at Δt = 0.01 s (the reference the
// multibody plant is measured against, issue 4).
#include <benchmark/benchmark.h>

#include <cmath>

#include "sim/arm.hpp"
#include "sim/arm_closed_form.hpp"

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

/// 1000 sample intervals of a sinusoidally driven arm, per Simbody integrator.
void BM_SimbodyBareIntegration(benchmark::State& state) {
  Arm arm;
  hinfmc::sim::SimulationOptions options;
  options.integrator = static_cast<hinfmc::sim::Integrator>(state.range(0));
  options.accuracy = 1e-6;
  for (auto _ : state) {
    arm.start(Eigen::Vector4d::Zero(), options);
    for (int k = 0; k < 1000; ++k) {
      const double t = 0.01 * k;
      benchmark::DoNotOptimize(
          arm.advance(Eigen::Vector2d(std::sin(2 * t), std::sin(2 * t)), 0.01));
    }
  }
  state.SetLabel(hinfmc::sim::to_string(options.integrator));
}
BENCHMARK(BM_SimbodyBareIntegration)
    ->Arg(static_cast<int>(hinfmc::sim::Integrator::RungeKuttaMerson))
    ->Arg(static_cast<int>(hinfmc::sim::Integrator::RungeKutta3))
    ->Unit(benchmark::kMillisecond);

}  // namespace
