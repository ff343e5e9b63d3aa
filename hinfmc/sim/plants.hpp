#pragma once
// The two plants of DESIGN.md §4, stepping over a sample interval Δt with zero-order-hold
// input u and process noise ω. Randomness never originates here: the caller draws ω and
// ΔA from its seeded streams and passes them in, so every run replays from its seed.
//
// Thread safety: a plant holds mutable state (and the multibody plant an Arm); use one
// plant per thread. Distinct plants share nothing.
#include <functional>
#include <memory>

#include "hinfmc/sim/arm.hpp"
#include "hinfmc/sim/nlpv_model.hpp"

namespace hinfmc::sim {

/// ΔA(t) = ΔA₀ · s(t), with s = 1 (constant) or s = cos(Ω t + φ) (time-varying), so that
/// ‖ΔA(t)‖₂ ≤ ‖ΔA₀‖₂ at all times.
struct ModelUncertainty {
  StateMatrix delta_A = StateMatrix::Zero();
  bool time_varying = false;
  double frequency = 1.0;  ///< Ω, rad/s
  double phase = 0.0;      ///< φ, rad
  StateMatrix at(double t) const;
};

/// The scheduling parameter ρ(t) ∈ [0, 1] of the plant's own A(ρ) (paper: 0.5 + 0.5 sin t).
using Schedule = std::function<double(double t)>;

enum class PlantIntegrator { RungeKutta4, Euler };

class Plant {
 public:
  virtual ~Plant() = default;
  virtual void reset(const State& x0, double t0) = 0;
  /// Advances [t, t + Δt] with u and ω held; returns x(t + Δt).
  virtual const State& step(const Input& u, const State& omega) = 0;
  virtual const State& state() const = 0;
  virtual double time() const = 0;
  /// w̃ = ẋ − (A_nominal(ρ)x + Bu + Φ(x)) at the current state: the disturbance seen by an
  /// observer built on the nominal model (for the empirical L2 gain, DESIGN.md §7).
  virtual State disturbance(const NlpvModel& nominal, double rho, const Input& u,
                            const State& omega) = 0;
};

/// `nlpv`: ẋ = A_true(ρ(t))x + Bu + Φ(x) + S(ΔA(t)x + ω), S the rows the truth's input
/// model drives (every row, or the acceleration rows for torque), integrated by classical RK4
/// (default) or forward Euler (the paper's MATLAB loop), ρ(t) evaluated at stage times.
class NlpvPlant final : public Plant {
 public:
  NlpvPlant(NlpvModel truth, ModelUncertainty uncertainty, Schedule rho, double dt,
            PlantIntegrator integrator = PlantIntegrator::RungeKutta4);
  void reset(const State& x0, double t0) override;
  const State& step(const Input& u, const State& omega) override;
  const State& state() const override { return x_; }
  double time() const override { return t_; }
  State disturbance(const NlpvModel& nominal, double rho, const Input& u,
                    const State& omega) override;

 private:
  State f(double t, const State& x, const Input& u, const State& omega) const;
  NlpvModel truth_;
  ModelUncertainty uncertainty_;
  Schedule rho_;
  double dt_;
  PlantIntegrator integrator_;
  State x_ = State::Zero();
  double t_ = 0;
};

/// `multibody`: the full nonlinear Simbody arm. The scenario's Bu, the ΔA·x perturbation
/// and ω are model-level accelerations; they reach the arm as joint generalized forces
///   τ_k = M(q_k) · S (B u_k + ΔA(t_k) x_k + ω_k),   S = rows 2 and 4 (the q̈ rows),
/// held over the interval (zero-order hold). The kinematic rows 1 and 3 of Bu, ΔA x and ω
/// have no physical counterpart in a rigid arm (θ̇ is a state, not an input) and are
/// dropped — documented in README.md. The arm carries the trial's payload; gravity and
/// friction act as in the real arm (x = 0 is the hanging rest).
class MultibodyPlant final : public Plant {
 public:
  MultibodyPlant(Arm& arm, InputMatrix B, ModelUncertainty uncertainty, double dt,
                 SimulationOptions options = {});
  void reset(const State& x0, double t0) override;
  const State& step(const Input& u, const State& omega) override;
  const State& state() const override { return x_; }
  double time() const override { return t_; }
  State disturbance(const NlpvModel& nominal, double rho, const Input& u,
                    const State& omega) override;
  /// The joint torques applied over the last interval (for tests and series output).
  const Vector2d& last_torque() const { return tau_; }

 private:
  Arm& arm_;
  InputMatrix B_;
  ModelUncertainty uncertainty_;
  double dt_;
  SimulationOptions options_;
  State x_ = State::Zero();
  double t_ = 0;
  Vector2d tau_ = Vector2d::Zero();
};

}  // namespace hinfmc::sim
