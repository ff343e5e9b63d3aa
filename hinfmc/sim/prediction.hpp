#pragma once
// How a model-based estimator predicts the nominal model over one sample interval
// [t_k, t_k + h] with u held (DESIGN.md §12), and the two derivatives a Kalman filter needs.
//
//   euler  x⁺ = x + h f(x, ρ_k, u)                 the paper's form; what the disk LMI certifies
//   rk4    the classical RK4 step of the nlpv plant (sim/plants.hpp) on the nominal model,
//          ρ at its stage times t_k, t_k + h/2, t_k + h
//   exact  the linear part discretized exactly, with Bu + Φ(x) and the noise held over the
//          interval as the plants hold them:  x⁺ = e^{hA}x + Γ(Bu + Φ(x)),
//          Γ = ∫₀ʰ e^{As} ds, A = A(ρ at t_k + h/2)
// with f(x, ρ, u) = A(ρ)x + Bu + Φ(x) (sim/nlpv_model.hpp).
//
// The derivatives, of the map above at x:
//   transition    Φ_k = ∂x⁺/∂x  (euler: I + hF; rk4: the chain rule through the four stages;
//                 exact: e^{hA} + Γ ∂Φ/∂x)
//   noise_input   Γ_k = ∂x⁺/∂ω for a process noise ω held over the interval and added to ẋ on
//                 the rows the model's input drives (the nlpv plant's ω; euler: hS,
//                 exact: ΓS, rk4: the chain rule), so the per-step covariance of a noise of
//                 intensity σ² is Q_k = σ² Γ_k Γ_kᵀ.
// On a linear model with constant ρ the rk4 derivatives are the polynomials
// Φ = Σ_{j≤4}(hA)ʲ/j! and Γ = h Σ_{j≤3}(hA)ʲ/(j+1)! (times S), tested.
//
// Thread safety: pure functions of their arguments.
#include "hinfmc/sim/nlpv_model.hpp"

namespace hinfmc::sim {

enum class Prediction { Euler, Rk4, Exact };

/// ρ over one interval: at its start, middle and end (RK4's stage times). A single ρ is
/// held over the interval (a measured schedule, and the tests' fixed ρ).
struct IntervalSchedule {
  double start = 0, middle = 0, end = 0;
  IntervalSchedule() = default;
  IntervalSchedule(double held) : start(held), middle(held), end(held) {}  // NOLINT: implicit
  IntervalSchedule(double at_start, double at_middle, double at_end)
      : start(at_start), middle(at_middle), end(at_end) {}
};

/// The prediction of x over one interval.
State predict(const NlpvModel& model, Prediction prediction, double h, const IntervalSchedule& rho,
              const State& x, const Input& u);

/// x⁺(x + δ) − x⁺(x) without the cancellation of subtracting two predictions: each stage
/// carries the deviation δx_i and evaluates Φ's difference as a∘(2 cos(x_i + δx_i/2) sin(δx_i/2))
/// (sin(x + d) − sin x, exactly). What the UKF's sigma points need: with its small spread
/// (α = 10⁻³) the subtraction would lose about ten digits.
State predict_deviation(const NlpvModel& model, Prediction prediction, double h,
                        const IntervalSchedule& rho, const State& x, const State& delta,
                        const Input& u);

struct LinearizedPrediction {
  State x;                  ///< x⁺
  StateMatrix transition;   ///< ∂x⁺/∂x
  StateMatrix noise_input;  ///< ∂x⁺/∂ω, ω held and added to ẋ on the driven rows
};
LinearizedPrediction linearize_prediction(const NlpvModel& model, Prediction prediction, double h,
                                          const IntervalSchedule& rho, const State& x,
                                          const Input& u);

/// e^{hA} and ∫₀ʰ e^{As} ds: the blocks Φ and Γ of exp(h [[A, I], [0, 0]]) = [[Φ, Γ], [0, I]]
/// (Van Loan), evaluated through that block structure: a Taylor series of degree 12 in
/// X = hA/2ˢ with ‖X‖₁ <= 1/4 (truncation below 3·10⁻¹⁸ relative), then s squarings of the
/// block matrix, [[Φ, Γ], [0, I]]² = [[Φ², (I + Φ)Γ], [0, I]].
struct HeldInputDiscretization {
  StateMatrix Phi;
  StateMatrix Gamma;
};
HeldInputDiscretization discretize_held_input(const StateMatrix& A, double h);

/// The number of squarings s for which ‖hA‖₁/2ˢ <= 1/4 (0 for a small hA).
int held_input_squarings(double norm1_hA);

}  // namespace hinfmc::sim
