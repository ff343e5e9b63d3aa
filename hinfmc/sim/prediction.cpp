#include "hinfmc/sim/prediction.hpp"

#include <cmath>

namespace hinfmc::sim {

namespace {

/// S: the identity on the rows the model's input drives (where the nlpv plant adds ω).
StateMatrix noise_entry(const NlpvModel& model) {
  return driven_rows(model.input, State::Ones()).asDiagonal();
}

/// ∂f/∂x = A(ρ) + diag(a cos x).
StateMatrix jacobian(const NlpvModel& model, const StateMatrix& A, const State& x) {
  return A + model.phi_jacobian(x);
}

LinearizedPrediction euler(const NlpvModel& model, double h, double rho, const State& x,
                           const Input& u) {
  const StateMatrix A = model.A(rho);
  return {x + h * (A * x + model.B * u + model.phi(x)),
          StateMatrix::Identity() + h * jacobian(model, A, x), h * noise_entry(model)};
}

/// The four stages of the plant's RK4 step, each with its derivatives by the chain rule:
/// stage i evaluates f at x_i = x + c_i h k_{i−1} (c = 0, 1/2, 1/2, 1), so
///   ∂k_i/∂x = F(x_i)(I + c_i h ∂k_{i−1}/∂x),  ∂k_i/∂ω = F(x_i) c_i h ∂k_{i−1}/∂ω + S.
LinearizedPrediction rk4(const NlpvModel& model, double h, const IntervalSchedule& rho,
                         const State& x, const Input& u) {
  const StateMatrix S = noise_entry(model);
  const State bu = model.B * u;
  const StateMatrix A_start = model.A(rho.start), A_middle = model.A(rho.middle),
                    A_end = model.A(rho.end);
  const StateMatrix* A_of[4] = {&A_start, &A_middle, &A_middle, &A_end};
  const double c[4] = {0, h / 2, h / 2, h};
  const double weight[4] = {1, 2, 2, 1};
  State k = State::Zero();
  StateMatrix dk_dx = StateMatrix::Zero(), dk_dw = StateMatrix::Zero();
  LinearizedPrediction out{x, StateMatrix::Identity(), StateMatrix::Zero()};
  for (int i = 0; i < 4; ++i) {
    const State x_i = x + c[i] * k;
    const StateMatrix F = jacobian(model, *A_of[i], x_i);
    dk_dx = F * (StateMatrix::Identity() + c[i] * dk_dx);
    dk_dw = F * (c[i] * dk_dw) + S;
    k = *A_of[i] * x_i + bu + model.phi(x_i);
    out.x += (h / 6 * weight[i]) * k;
    out.transition += (h / 6 * weight[i]) * dk_dx;
    out.noise_input += (h / 6 * weight[i]) * dk_dw;
  }
  return out;
}

LinearizedPrediction exact(const NlpvModel& model, double h, double rho_middle, const State& x,
                           const Input& u) {
  const HeldInputDiscretization d = discretize_held_input(model.A(rho_middle), h);
  return {d.Phi * x + d.Gamma * (model.B * u + model.phi(x)),
          d.Phi + d.Gamma * model.phi_jacobian(x), d.Gamma * noise_entry(model)};
}

/// a∘(sin(x + d) − sin x) = a∘(2 cos(x + d/2) sin(d/2)).
State phi_difference(const NlpvModel& model, const State& x, const State& d) {
  const State half = 0.5 * d;
  return model.phi_weights().cwiseProduct(
      (2 * (x + half).array().cos() * half.array().sin()).matrix());
}

}  // namespace

int held_input_squarings(double norm1_hA) {
  int s = 0;
  while (norm1_hA > 0.25 && s < 64) norm1_hA /= 2, ++s;
  return s;
}

HeldInputDiscretization discretize_held_input(const StateMatrix& A, double h) {
  const int s = held_input_squarings((h * A).cwiseAbs().colwise().sum().maxCoeff());
  const double h_scaled = std::ldexp(h, -s);
  const StateMatrix X = h_scaled * A;
  // G = Σ_{j≤12} Xʲ/(j+1)! by Horner: G = I + X/2 (I + X/3 (… (I + X/13))).
  constexpr int kDegree = 12;
  StateMatrix G = StateMatrix::Identity();
  for (int j = kDegree; j >= 1; --j) G = StateMatrix::Identity() + (1.0 / (j + 1)) * (X * G);
  HeldInputDiscretization d{StateMatrix::Identity() + X * G, h_scaled * G};
  for (int i = 0; i < s; ++i) {
    d.Gamma = d.Gamma + d.Phi * d.Gamma;
    d.Phi = d.Phi * d.Phi;
  }
  return d;
}

LinearizedPrediction linearize_prediction(const NlpvModel& model, Prediction prediction, double h,
                                          const IntervalSchedule& rho, const State& x,
                                          const Input& u) {
  switch (prediction) {
    case Prediction::Rk4:
      return rk4(model, h, rho, x, u);
    case Prediction::Exact:
      return exact(model, h, rho.middle, x, u);
    case Prediction::Euler:
      break;
  }
  return euler(model, h, rho.start, x, u);
}

State predict_deviation(const NlpvModel& model, Prediction prediction, double h,
                        const IntervalSchedule& rho, const State& x, const State& delta,
                        const Input& u) {
  switch (prediction) {
    case Prediction::Rk4: {
      const StateMatrix A_start = model.A(rho.start), A_middle = model.A(rho.middle),
                        A_end = model.A(rho.end);
      const StateMatrix* A_of[4] = {&A_start, &A_middle, &A_middle, &A_end};
      const double c[4] = {0, h / 2, h / 2, h};
      const double weight[4] = {1, 2, 2, 1};
      const State bu = model.B * u;
      State k = State::Zero(), dk = State::Zero(), out = delta;
      for (int i = 0; i < 4; ++i) {
        const State x_i = x + c[i] * k;
        const State d_i = delta + c[i] * dk;
        dk = *A_of[i] * d_i + phi_difference(model, x_i, d_i);
        k = *A_of[i] * x_i + bu + model.phi(x_i);
        out += (h / 6 * weight[i]) * dk;
      }
      return out;
    }
    case Prediction::Exact: {
      const HeldInputDiscretization d = discretize_held_input(model.A(rho.middle), h);
      return d.Phi * delta + d.Gamma * phi_difference(model, x, delta);
    }
    case Prediction::Euler:
      break;
  }
  return delta + h * (model.A(rho.start) * delta + phi_difference(model, x, delta));
}

State predict(const NlpvModel& model, Prediction prediction, double h, const IntervalSchedule& rho,
              const State& x, const Input& u) {
  switch (prediction) {
    case Prediction::Rk4: {
      const StateMatrix A_middle = model.A(rho.middle);
      const State bu = model.B * u;
      const State k1 = model.A(rho.start) * x + bu + model.phi(x);
      const State x2 = x + h / 2 * k1;
      const State k2 = A_middle * x2 + bu + model.phi(x2);
      const State x3 = x + h / 2 * k2;
      const State k3 = A_middle * x3 + bu + model.phi(x3);
      const State x4 = x + h * k3;
      const State k4 = model.A(rho.end) * x4 + bu + model.phi(x4);
      return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    case Prediction::Exact: {
      const HeldInputDiscretization d = discretize_held_input(model.A(rho.middle), h);
      return d.Phi * x + d.Gamma * (model.B * u + model.phi(x));
    }
    case Prediction::Euler:
      break;
  }
  return x + h * model.derivative(x, rho.start, u);
}

}  // namespace hinfmc::sim
