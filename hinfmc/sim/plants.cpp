#include "hinfmc/sim/plants.hpp"

#include <cmath>
#include <stdexcept>

namespace hinfmc::sim {

StateMatrix ModelUncertainty::at(double t) const {
  return time_varying ? StateMatrix(delta_A * std::cos(frequency * t + phase)) : delta_A;
}

NlpvPlant::NlpvPlant(NlpvModel truth, ModelUncertainty uncertainty, Schedule rho, double dt,
                     PlantIntegrator integrator)
    : truth_(std::move(truth)),
      uncertainty_(std::move(uncertainty)),
      rho_(std::move(rho)),
      dt_(dt),
      integrator_(integrator) {
  if (!(dt > 0)) throw std::invalid_argument("plant dt must be > 0");
}

void NlpvPlant::reset(const State& x0, double t0) {
  x_ = x0;
  t_ = t0;
}

State NlpvPlant::f(double t, const State& x, const Input& u, const State& omega) const {
  return truth_.derivative(x, rho_(t), u) +
         driven_rows(truth_.input, State(uncertainty_.at(t) * x + omega));
}

const State& NlpvPlant::step(const Input& u, const State& omega) {
  if (integrator_ == PlantIntegrator::Euler) {
    x_ += dt_ * f(t_, x_, u, omega);
  } else {
    const double h = dt_;
    const State k1 = f(t_, x_, u, omega);
    const State k2 = f(t_ + h / 2, x_ + h / 2 * k1, u, omega);
    const State k3 = f(t_ + h / 2, x_ + h / 2 * k2, u, omega);
    const State k4 = f(t_ + h, x_ + h * k3, u, omega);
    x_ += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  t_ += dt_;
  return x_;
}

State NlpvPlant::disturbance(const NlpvModel& nominal, double rho, const Input& u,
                             const State& omega) {
  return f(t_, x_, u, omega) - nominal.derivative(x_, rho, u);
}

MultibodyPlant::MultibodyPlant(Arm& arm, InputMatrix B, ModelUncertainty uncertainty, double dt,
                               SimulationOptions options)
    : arm_(arm),
      B_(std::move(B)),
      uncertainty_(std::move(uncertainty)),
      dt_(dt),
      options_(options) {
  if (!(dt > 0)) throw std::invalid_argument("plant dt must be > 0");
}

void MultibodyPlant::reset(const State& x0, double t0) {
  x_ = x0;
  t_ = t0;
  arm_.start(x0, options_, t0);
}

namespace {

/// τ = M(q) S a: the joint torques that produce the model-level accelerations a (by
/// Simbody's M·v operator: no realization, no explicit M).
Vector2d torque_for(Arm& arm, const State& x, const State& acceleration) {
  return arm.mass_times(Vector2d(x[0], x[2]), Vector2d(acceleration[1], acceleration[3]));
}

}  // namespace

const State& MultibodyPlant::step(const Input& u, const State& omega) {
  const State acceleration = B_ * u + uncertainty_.at(t_) * x_ + omega;
  tau_ = acceleration.isZero(0.0) ? Vector2d::Zero() : torque_for(arm_, x_, acceleration);
  x_ = arm_.advance(tau_, dt_);
  t_ += dt_;
  return x_;
}

State MultibodyPlant::disturbance(const NlpvModel& nominal, double rho, const Input& u,
                                  const State& omega) {
  const State acceleration = B_ * u + uncertainty_.at(t_) * x_ + omega;
  const Vector2d tau = torque_for(arm_, x_, acceleration);
  const Vector2d qdd = arm_.accelerations(x_, tau);
  return State(x_[1], qdd[0], x_[3], qdd[1]) - nominal.derivative(x_, rho, u);
}

}  // namespace hinfmc::sim
