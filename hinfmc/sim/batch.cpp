// The batch kernels of sim/batch.hpp. Each follows its reference in sim/estimators.cpp and
// sim/plants.cpp equation for equation, in the same order of operations where that order
// is free, so that the two agree to rounding (tests/sim/batch_test.cpp).
#include "hinfmc/sim/batch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hinfmc/sim/lanes.hpp"

namespace hinfmc::sim {

using namespace lanes;

State lane_state(const BatchState& x, int lane) {
  State out;
  for (int j = 0; j < kStates; ++j) out[j] = x[static_cast<std::size_t>(j)][lane];
  return out;
}

void set_lane(BatchState& x, int lane, const State& value) {
  for (int j = 0; j < kStates; ++j) x[static_cast<std::size_t>(j)][lane] = value[j];
}

const char* lane_instruction_set() {
#if defined(__AVX__)
  return "avx";
#else
  return "sse2";
#endif
}

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kPi = 3.14159265358979323846;

}  // namespace

LaneElementary lane_elementary(const Lanes& x) {
  LaneElementary out;
  const Lane v = load(x);
  store(out.sin, lanes::sin(v));
  store(out.cos, lanes::cos(v));
  Lane s, c;
  lanes::sincos(v, s, c);
  store(out.sincos_sin, s);
  store(out.sincos_cos, c);
  store(out.log, lanes::log(v));
  return out;
}

void box_muller(const Lanes& u1, const Lanes& u2, Lanes& z_cos, Lanes& z_sin) {
  const Lane radius = lanes::sqrt(splat(-2.0) * lanes::log(load(u1)));
  Lane s, c;
  lanes::sincos(splat(kTwoPi) * load(u2), s, c);
  store(z_cos, radius * c);
  store(z_sin, radius * s);
}

void box_muller_one(double u1, double u2, double& z_cos, double& z_sin) {
  const double radius = __builtin_sqrt(-2.0 * Sleef_cinz_logd1_u10purec(u1));
  const Sleef_double_2 sc = Sleef_cinz_sincosd1_u10purec(kTwoPi * u2);
  z_cos = radius * sc.y;
  z_sin = radius * sc.x;
}

namespace {

// --- shared algebra -------------------------------------------------------------------

/// The measured state of each output row (C selects states: sim/estimators.cpp checks).
struct Selector {
  int p = 0;
  int state[kMaxOutputs] = {};
  explicit Selector(const OutputMatrix& C) : p(static_cast<int>(C.rows())) {
    if (p < 1) throw std::invalid_argument("the batch kernels need a measured output");
    for (int r = 0; r < p; ++r) {
      Eigen::Index column = 0;
      C.row(r).maxCoeff(&column);
      state[r] = static_cast<int>(column);
      // A plain loop: batch.cpp instantiates no Eigen reduction (sim/CMakeLists.txt).
      bool selects = C(r, column) == 1.0;
      for (Eigen::Index j = 0; j < C.cols(); ++j) selects &= j == column || C(r, j) == 0.0;
      if (!selects)
        throw std::invalid_argument("the batch kernels need a C that selects measured states");
    }
  }
};

/// A(ρ) = (1 − ρ)A₁ + ρA₂ per lane.
StateMat blend(const StateMat& A1, const StateMat& A2, Lane rho) {
  StateMat A;
  const Lane one_minus = splat(1.0) - rho;
  for (int i = 0; i < kStates; ++i)
    for (int j = 0; j < kStates; ++j) A.m[i][j] = one_minus * A1.m[i][j] + rho * A2.m[i][j];
  return A;
}

/// B u, the same in every lane (u is a function of time).
StateVec input_term(const InputMatrix& B, const Input& u) {
  StateVec out;
  for (int j = 0; j < kStates; ++j) {
    double bu = 0;
    for (Eigen::Index i = 0; i < u.size(); ++i) bu = i == 0 ? B(j, i) * u[i] : bu + B(j, i) * u[i];
    out.m[j][0] = splat(bu);
  }
  return out;
}

template <int N>
Mat<N - 1, N - 1> minor_of(const Mat<N, N>& M, int row, int column) {
  Mat<N - 1, N - 1> out;
  for (int i = 0, oi = 0; i < N; ++i) {
    if (i == row) continue;
    for (int j = 0, oj = 0; j < N; ++j) {
      if (j == column) continue;
      out.m[oi][oj++] = M.m[i][j];
    }
    ++oi;
  }
  return out;
}

template <int N>
Lane determinant(const Mat<N, N>& M) {
  if constexpr (N == 1) {
    return M.m[0][0];
  } else if constexpr (N == 2) {
    return M.m[0][0] * M.m[1][1] - M.m[0][1] * M.m[1][0];
  } else {
    Lane det = M.m[0][0] * determinant(minor_of(M, 0, 0));
    for (int j = 1; j < N; ++j) {
      const Lane term = M.m[0][j] * determinant(minor_of(M, 0, j));
      det = (j % 2 == 0) ? det + term : det - term;
    }
    return det;
  }
}

/// M⁻¹ by cofactors (the adjugate over the determinant), N <= 4: branch-free, and what a
/// singular M gives (±inf, NaN) stays in its lane.
template <int N>
Mat<N, N> inverse(const Mat<N, N>& M) {
  Mat<N, N> out;
  if constexpr (N == 1) {
    out.m[0][0] = splat(1.0) / M.m[0][0];
  } else {
    const Lane inverse_det = splat(1.0) / determinant(M);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        const Lane cofactor = determinant(minor_of(M, i, j));
        out.m[j][i] = ((i + j) % 2 == 0 ? cofactor : -cofactor) * inverse_det;
      }
  }
  return out;
}

/// K = P⁻Cᵀ(CP⁻Cᵀ + rI)⁻¹ for a selector C with P outputs, as a 4 × P matrix.
template <int P>
Mat<kStates, P> gain(const StateMat& P_pred, const Selector& C, Lane r) {
  Mat<kStates, P> PCt;
  for (int i = 0; i < kStates; ++i)
    for (int o = 0; o < P; ++o) PCt.m[i][o] = P_pred.m[i][C.state[o]];
  Mat<P, P> S;
  for (int a = 0; a < P; ++a)
    for (int b = 0; b < P; ++b) S.m[a][b] = PCt.m[C.state[a]][b];
  for (int a = 0; a < P; ++a) S.m[a][a] += r;
  return PCt * inverse(S);
}

/// K C as a 4 × 4 matrix (C selects states).
template <int P>
StateMat gain_times_selector(const Mat<kStates, P>& K, const Selector& C) {
  StateMat KC;
  for (int i = 0; i < kStates; ++i)
    for (int j = 0; j < kStates; ++j) KC.m[i][j] = splat(0.0);
  for (int i = 0; i < kStates; ++i)
    for (int o = 0; o < P; ++o) KC.m[i][C.state[o]] += K.m[i][o];
  return KC;
}

/// y − C x̄ for the first P outputs.
template <int P>
Vec<P> innovation(const BatchOutput& y, const Selector& C, const StateVec& x) {
  Vec<P> out;
  for (int o = 0; o < P; ++o)
    out.m[o][0] = load(y[static_cast<std::size_t>(o)]) - x.m[C.state[o]][0];
  return out;
}

/// Calls f(std::integral_constant<int, p>) for the selector's p outputs (1..4).
template <typename Function>
void with_outputs(const Selector& C, Function&& f) {
  switch (C.p) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    default:
      return f(std::integral_constant<int, 4>{});
  }
}

/// joseph_update() of sim/estimators.hpp per lane.
void joseph_update(StateVec& x, StateMat& P, const Selector& C, Lane r, const BatchOutput& y) {
  with_outputs(C, [&](auto p) {
    const Mat<kStates, p()> K = gain<p()>(P, C, r);
    x = x + K * innovation<p()>(y, C, x);
    const StateMat I_KC = identity<kStates>() - gain_times_selector(K, C);
    P = I_KC * P * transpose(I_KC) + r * (K * transpose(K));
    P = symmetrized(P);
  });
}

/// θ into (−π, π] (wrapped() of sim/estimators.cpp).
Lane wrapped(Lane angle) {
  const Lane turned = angle - splat(2 * kPi) * lanes::floor((angle + splat(kPi)) / splat(2 * kPi));
  return select(turned == splat(-kPi), splat(kPi), turned);
}

void wrap_angles(StateVec& x) {
  x.m[0][0] = wrapped(x.m[0][0]);
  x.m[2][0] = wrapped(x.m[2][0]);
}

/// The nominal model in lanes: A₁, A₂, the weights a of Φ, and B (shared).
struct LaneModel {
  StateMat A1, A2;
  StateVec a;
  InputMatrix B;
  bool torque;  ///< the input model drives rows 2 and 4 only
  explicit LaneModel(const NlpvModel& model)
      : A1(splat<kStates, kStates>(model.A1)),
        A2(splat<kStates, kStates>(model.A2)),
        a(splat<kStates, 1>(model.phi_weights())),
        B(model.B),
        torque(model.input == InputModel::Torque) {}
};

void sincos(const StateVec& x, StateVec& s, StateVec& c) {
  for (int j = 0; j < kStates; ++j) lanes::sincos(x.m[j][0], s.m[j][0], c.m[j][0]);
}

StateVec hadamard(const StateVec& a, const StateVec& b) {
  StateVec out;
  for (int j = 0; j < kStates; ++j) out.m[j][0] = a.m[j][0] * b.m[j][0];
  return out;
}

StateVec sin(const StateVec& x) {
  StateVec out;
  for (int j = 0; j < kStates; ++j) out.m[j][0] = lanes::sin(x.m[j][0]);
  return out;
}

/// The predictions of sim/prediction.hpp in lanes, the same equations in the same order.
/// prepare() computes what one interval's predictions share (A(ρ) at the stage times; the
/// exact prediction's e^{hA} and Γ), then predict(), deviation() and linearize() use it. The
/// exact prediction scales hA(ρ) by one number of squarings for every lane and step:
/// ‖A(ρ)‖₁ <= max(‖A₁‖₁, ‖A₂‖₁) for ρ in [0, 1], so the vertices' bound serves every ρ (the
/// reference picks its own from each A, which changes the result by rounding only).
class LanePredictor {
 public:
  struct Step {
    StateMat A_start, A_middle, A_end;
    StateMat Phi, Gamma;  ///< exact only
  };

  LanePredictor(const NlpvModel& model, Prediction prediction, double h)
      : model_(model), prediction_(prediction), h_(h) {
    noise_entry_ = identity<kStates>();
    if (model_.torque) noise_entry_.m[0][0] = noise_entry_.m[2][2] = splat(0.0);
    const auto norm1 = [h](const StateMatrix& A) {
      double worst = 0;
      for (int j = 0; j < kStates; ++j) {
        double column = 0;
        for (int i = 0; i < kStates; ++i) column += std::abs(h * A(i, j));
        worst = std::max(worst, column);
      }
      return worst;
    };
    squarings_ = held_input_squarings(std::max(norm1(model.A1), norm1(model.A2)));
  }
  Prediction kind() const { return prediction_; }
  /// S: the identity on the rows the model's input drives, where a plant adds ω (the Euler
  /// prediction's noise input is ΔtS).
  const StateMat& noise_entry() const { return noise_entry_; }

  Step prepare(const LaneSchedule& rho) const {
    Step step;
    step.A_start = A(rho.start);
    if (prediction_ == Prediction::Euler) return step;
    step.A_middle = A(rho.middle);
    step.A_end = A(rho.end);
    if (prediction_ == Prediction::Exact) discretize(step.A_middle, step.Phi, step.Gamma);
    return step;
  }

  /// x⁺ of the prediction (Euler: x + h f(x, ρ_start, u)).
  StateVec predict(const Step& step, const StateVec& x, const StateVec& bu) const {
    switch (prediction_) {
      case Prediction::Rk4: {
        const Lane half = splat(h_ / 2);
        const StateVec k1 = f(step.A_start, x, bu);
        const StateVec k2 = f(step.A_middle, x + half * k1, bu);
        const StateVec k3 = f(step.A_middle, x + half * k2, bu);
        const StateVec k4 = f(step.A_end, x + splat(h_) * k3, bu);
        return x + splat(h_ / 6) * (k1 + splat(2.0) * k2 + splat(2.0) * k3 + k4);
      }
      case Prediction::Exact:
        return step.Phi * x + step.Gamma * (bu + hadamard(model_.a, sin(x)));
      case Prediction::Euler:
        break;
    }
    return x + splat(h_) * f(step.A_start, x, bu);
  }

  /// x⁺(x + δ) − x⁺(x) (predict_deviation() of sim/prediction.hpp).
  StateVec deviation(const Step& step, const StateVec& x, const StateVec& delta,
                     const StateVec& bu) const {
    switch (prediction_) {
      case Prediction::Rk4: {
        StateVec k = zero<kStates, 1>(), dk = zero<kStates, 1>(), out = delta;
        for (int i = 0; i < 4; ++i) {
          const StateMat& A = stage_A(step, i);
          const Lane c = splat(kStageStart[i] * h_);
          const StateVec x_i = x + c * k;
          const StateVec d_i = delta + c * dk;
          dk = A * d_i + phi_difference(x_i, d_i);
          k = A * x_i + bu + hadamard(model_.a, sin(x_i));
          out = out + splat(h_ / 6 * kStageWeight[i]) * dk;
        }
        return out;
      }
      case Prediction::Exact:
        return step.Phi * delta + step.Gamma * phi_difference(x, delta);
      case Prediction::Euler:
        break;
    }
    return delta + splat(h_) * (step.A_start * delta + phi_difference(x, delta));
  }

  /// x⁺, ∂x⁺/∂x and ∂x⁺/∂ω (linearize_prediction() of sim/prediction.hpp) for the rk4 and
  /// exact predictions.
  void linearize(const Step& step, const StateVec& x, const StateVec& bu, StateVec& x_next,
                 StateMat& transition, StateMat& noise_input) const {
    const StateMat& S = noise_entry_;
    if (prediction_ == Prediction::Exact) {
      StateVec s, c;
      sincos(x, s, c);
      x_next = step.Phi * x + step.Gamma * (bu + hadamard(model_.a, s));
      transition = step.Phi + step.Gamma * diagonal(hadamard(model_.a, c));
      noise_input = step.Gamma * S;
      return;
    }
    StateVec k = zero<kStates, 1>();
    StateMat dk_dx = zero<kStates, kStates>(), dk_dw = zero<kStates, kStates>();
    x_next = x;
    transition = identity<kStates>();
    noise_input = zero<kStates, kStates>();
    for (int i = 0; i < 4; ++i) {
      const StateMat& A = stage_A(step, i);
      const Lane c = splat(kStageStart[i] * h_);
      const StateVec x_i = x + c * k;
      StateVec s, cos_x;
      sincos(x_i, s, cos_x);
      const StateMat F = A + diagonal(hadamard(model_.a, cos_x));
      dk_dx = F * (identity<kStates>() + c * dk_dx);
      dk_dw = F * (c * dk_dw) + S;
      k = A * x_i + bu + hadamard(model_.a, s);
      const Lane w = splat(h_ / 6 * kStageWeight[i]);
      x_next = x_next + w * k;
      transition = transition + w * dk_dx;
      noise_input = noise_input + w * dk_dw;
    }
  }

 private:
  static constexpr double kStageStart[4] = {0, 0.5, 0.5, 1};  ///< c_i: x_i = x + c_i h k_{i−1}
  static constexpr double kStageWeight[4] = {1, 2, 2, 1};

  template <int R, int C>
  static Mat<R, C> zero() {
    Mat<R, C> out;
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < C; ++j) out.m[i][j] = splat(0.0);
    return out;
  }
  static StateMat diagonal(const StateVec& d) {
    StateMat out = zero<kStates, kStates>();
    for (int j = 0; j < kStates; ++j) out.m[j][j] = d.m[j][0];
    return out;
  }
  static const StateMat& stage_A(const Step& step, int i) {
    return i == 0 ? step.A_start : i == 3 ? step.A_end : step.A_middle;
  }
  StateMat A(const Lanes& rho) const { return blend(model_.A1, model_.A2, load(rho)); }
  StateVec f(const StateMat& A, const StateVec& x, const StateVec& bu) const {
    return A * x + bu + hadamard(model_.a, sin(x));
  }
  /// a∘(sin(x + d) − sin x) = a∘(2 cos(x + d/2) sin(d/2)).
  StateVec phi_difference(const StateVec& x, const StateVec& d) const {
    StateVec out;
    for (int j = 0; j < kStates; ++j) {
      const Lane half = splat(0.5) * d.m[j][0];
      out.m[j][0] =
          model_.a.m[j][0] * (splat(2.0) * lanes::cos(x.m[j][0] + half) * lanes::sin(half));
    }
    return out;
  }
  /// discretize_held_input() of sim/prediction.cpp with this predictor's squarings.
  void discretize(const StateMat& A, StateMat& Phi, StateMat& Gamma) const {
    const double h_scaled = std::ldexp(h_, -squarings_);
    const StateMat X = splat(h_scaled) * A;
    constexpr int kDegree = 12;
    StateMat G = identity<kStates>();
    for (int j = kDegree; j >= 1; --j) G = identity<kStates>() + splat(1.0 / (j + 1)) * (X * G);
    Phi = identity<kStates>() + X * G;
    Gamma = splat(h_scaled) * G;
    for (int i = 0; i < squarings_; ++i) {
      Gamma = Gamma + Phi * Gamma;
      Phi = Phi * Phi;
    }
  }

  LaneModel model_;
  Prediction prediction_;
  double h_;
  int squarings_ = 0;
  StateMat noise_entry_;
};

/// Q_k = Q_d + σ_h² Γ_k Γ_kᵀ (KalmanNoise).
StateMat step_covariance(const StateMat& Q_d, double held_variance, const StateMat& noise_input) {
  if (held_variance == 0) return Q_d;
  return Q_d + splat(held_variance) * (noise_input * transpose(noise_input));
}

// --- the estimators -------------------------------------------------------------------

class BatchHinf final : public BatchEstimator {
 public:
  BatchHinf(const NlpvModel& model, const OutputMatrix& C, const GainMatrix& L1,
            const GainMatrix& L2, double dt, Prediction prediction)
      : model_(model), predictor_(model, prediction, dt), C_(C), dt_(dt) {
    if (L1.cols() != C.rows() || L2.cols() != C.rows())
      throw std::invalid_argument("observer gains must be 4 x p with p = rows of C");
    static_cast<void>(HinfObserver(model, C, L1, L2, dt));  // the reference's other checks
    for (int i = 0; i < kStates; ++i)
      for (int o = 0; o < C_.p; ++o) {
        L1_.m[i][o] = splat(L1(i, o));
        L2_.m[i][o] = splat(L2(i, o));
      }
  }
  void reset(const BatchState& x_hat0, const BatchOutput& /*y0*/) override { x_hat_ = x_hat0; }
  void step(const LaneSchedule& schedule, const Input& u, const BatchOutput& y_next) override {
    const Lane rho = load(schedule.start);
    const StateVec x = load(x_hat_);
    const StateVec predicted =
        predictor_.predict(predictor_.prepare(schedule), x, input_term(model_.B, u));
    StateVec x_next = predicted;
    const Lane one_minus = splat(1.0) - rho;
    for (int i = 0; i < kStates; ++i) {
      Lane correction = splat(0.0);
      for (int o = 0; o < C_.p; ++o) {
        const Lane L = one_minus * L1_.m[i][o] + rho * L2_.m[i][o];
        const Lane innovation_o =
            load(y_next[static_cast<std::size_t>(o)]) - predicted.m[C_.state[o]][0];
        correction = o == 0 ? L * innovation_o : correction + L * innovation_o;
      }
      x_next.m[i][0] = predicted.m[i][0] + splat(dt_) * correction;
    }
    store(x_hat_, x_next);
  }
  const BatchState& estimate() const override { return x_hat_; }

 private:
  LaneModel model_;
  LanePredictor predictor_;
  Selector C_;
  double dt_;
  Mat<kStates, kMaxOutputs> L1_{}, L2_{};
  BatchState x_hat_{};
};

class BatchPaperEkf final : public BatchEstimator {
 public:
  BatchPaperEkf(const NlpvModel& model, const OutputMatrix& C, double dt,
                const PaperEkfOptions& options)
      : model_(model), C_(C), dt_(dt), options_(options) {
    static_cast<void>(
        PaperExtendedKalmanFilter(model, C, dt, options));  // validates as the reference does
  }
  void reset(const BatchState& x_hat0, const BatchOutput& /*y0*/) override {
    x_hat_ = x_hat0;
    P_ = splat(options_.p0) * identity<kStates>();
  }
  void step(const LaneSchedule& schedule, const Input& /*u: eq. 31 has no Bu*/,
            const BatchOutput& y_next) override {
    const Lane rho = load(schedule.start);
    StateVec x = load(x_hat_);
    const StateMat A = blend(model_.A1, model_.A2, rho);
    StateVec s, c;
    sincos(x, s, c);
    StateMat F = A;
    for (int j = 0; j < kStates; ++j) F.m[j][j] += splat(0.1) * c.m[j][0];
    x = x + splat(dt_) * (A * x + hadamard(model_.a, s));
    const StateMat Ft = transpose(F);
    StateMat P = P_ + splat(dt_) * (F * P_ + P_ * Ft + splat(options_.q) * identity<kStates>());

    // Eq. (34): the plain update (I − KC)P⁻, not Joseph's, as printed.
    with_outputs(C_, [&](auto p) {
      const Mat<kStates, p()> K = gain<p()>(P, C_, splat(options_.r));
      x = x + K * innovation<p()>(y_next, C_, x);
      P = (identity<kStates>() - gain_times_selector(K, C_)) * P;
    });

    const Lane clip = splat(options_.clip);
    for (int j = 0; j < kStates; ++j) {
      const Lane v = x.m[j][0];
      x.m[j][0] = select(v < -clip, -clip, select(v > clip, clip, v));
    }
    P = symmetrized(P);
    Lane largest = P.m[0][0];
    for (int j = 1; j < kStates; ++j) largest = select(P.m[j][j] > largest, P.m[j][j], largest);
    const Lane p_max = splat(options_.p_max);
    const Lane scale = select(largest > p_max, p_max / largest, splat(1.0));
    P_ = scale * P;
    store(x_hat_, x);
  }
  const BatchState& estimate() const override { return x_hat_; }

 private:
  LaneModel model_;
  Selector C_;
  double dt_;
  PaperEkfOptions options_;
  BatchState x_hat_{};
  StateMat P_{};
};

class BatchDiscreteEkf final : public BatchEstimator {
 public:
  BatchDiscreteEkf(const NlpvModel& model, const OutputMatrix& C, double dt,
                   const DiscreteFilterOptions& options)
      : model_(model),
        predictor_(model, options.prediction, dt),
        C_(C),
        dt_(dt),
        options_(options),
        Q_d_(splat<kStates, kStates>(options.noise.Q_d())) {
    static_cast<void>(
        DiscreteExtendedKalmanFilter(model, C, dt, options));  // validates as the reference does
  }
  void reset(const BatchState& x_hat0, const BatchOutput& /*y0*/) override {
    x_hat_ = x_hat0;
    P_ = splat(options_.p0) * identity<kStates>();
  }
  void step(const LaneSchedule& schedule, const Input& u, const BatchOutput& y_next) override {
    StateVec x = load(x_hat_);
    const double held = options_.noise.held_variance;
    if (options_.prediction == Prediction::Euler) {
      StateVec s, c;
      sincos(x, s, c);
      const StateMat A = blend(model_.A1, model_.A2, load(schedule.start));
      const Lane dt = splat(dt_);
      StateMat Phi = dt * A;
      for (int j = 0; j < kStates; ++j)
        Phi.m[j][j] += splat(1.0) + dt * (model_.a.m[j][0] * c.m[j][0]);
      x = x + dt * (A * x + input_term(model_.B, u) + hadamard(model_.a, s));
      P_ = Phi * P_ * transpose(Phi) +
           (held == 0 ? Q_d_ : step_covariance(Q_d_, held, dt * predictor_.noise_entry()));
    } else {
      StateVec x_next;
      StateMat Phi, noise_input;
      predictor_.linearize(predictor_.prepare(schedule), x, input_term(model_.B, u), x_next, Phi,
                           noise_input);
      x = x_next;
      P_ = Phi * P_ * transpose(Phi) + step_covariance(Q_d_, held, noise_input);
    }
    joseph_update(x, P_, C_, splat(options_.noise.r), y_next);
    if (options_.wrap_angles) wrap_angles(x);
    store(x_hat_, x);
  }
  const BatchState& estimate() const override { return x_hat_; }

 private:
  LaneModel model_;
  LanePredictor predictor_;
  Selector C_;
  double dt_;
  DiscreteFilterOptions options_;
  StateMat Q_d_;
  BatchState x_hat_{};
  StateMat P_{};
};

class BatchUkf final : public BatchEstimator {
 public:
  BatchUkf(const NlpvModel& model, const OutputMatrix& C, double dt,
           const UnscentedOptions& options)
      : model_(model),
        predictor_(model, options.filter.prediction, dt),
        C_(C),
        dt_(dt),
        options_(options),
        weights_(options),
        Q_d_(splat<kStates, kStates>(options.filter.noise.Q_d())) {
    static_cast<void>(
        UnscentedKalmanFilter(model, C, dt, options));  // validates as the reference does
  }
  void reset(const BatchState& x_hat0, const BatchOutput& /*y0*/) override {
    x_hat_ = x_hat0;
    P_ = splat(options_.filter.p0) * identity<kStates>();
  }
  void step(const LaneSchedule& schedule, const Input& u, const BatchOutput& y_next) override {
    // UnscentedKalmanFilter::predict(): the sigma points through the Euler map in closed
    // form (sim/estimators.cpp explains the odd and even parts), or through the rk4 or exact
    // prediction as unscented_transform() takes them.
    const StateVec x = load(x_hat_);
    // The Cholesky factor L of P, lane by lane in lock step; a lane whose pivot is not
    // positive has no factor (Eigen's LLT fails there) and its estimate becomes NaN. A NaN
    // pivot counts as a failure here; Eigen's LLT lets it through, and the reference's
    // estimate turns NaN at the same step all the same.
    StateMat L;
    Mask failed = splat(0.0) != splat(0.0);
    for (int j = 0; j < kStates; ++j) {
      for (int i = 0; i < kStates; ++i) L.m[i][j] = splat(0.0);
      Lane pivot = P_.m[j][j];
      for (int k = 0; k < j; ++k) pivot -= L.m[j][k] * L.m[j][k];
      failed |= ~(pivot > splat(0.0));  // NaN fails too
      const Lane diagonal = lanes::sqrt(pivot);
      L.m[j][j] = diagonal;
      for (int i = j + 1; i < kStates; ++i) {
        Lane v = P_.m[i][j];
        for (int k = 0; k < j; ++k) v -= L.m[i][k] * L.m[j][k];
        L.m[i][j] = v / diagonal;
      }
    }
    const SigmaPointWeights& w = weights_;
    const Lane dt = splat(dt_);
    const StateMat S = splat(w.spread) * L;
    const StateVec bu = input_term(model_.B, u);
    StateVec mean;
    StateMat P;
    const LanePredictor::Step step = predictor_.prepare(schedule);
    if (predictor_.kind() == Prediction::Euler)
      euler_sigma_points(x, S, step.A_start, bu, dt, mean, P);
    else
      sigma_points(step, x, S, bu, mean, P);
    const double held = options_.filter.noise.held_variance;
    if (held == 0) {
      P = P + Q_d_;
    } else {
      StateVec x_next;
      StateMat Phi, noise_input;
      if (predictor_.kind() == Prediction::Euler)
        noise_input = dt * predictor_.noise_entry();
      else
        predictor_.linearize(step, x, bu, x_next, Phi, noise_input);
      P = P + step_covariance(Q_d_, held, noise_input);
    }
    joseph_update(mean, P, C_, splat(options_.filter.noise.r), y_next);
    if (options_.filter.wrap_angles) wrap_angles(mean);
    const Lane nan = splat(std::numeric_limits<double>::quiet_NaN());
    for (int j = 0; j < kStates; ++j) {
      mean.m[j][0] = select(failed, nan, mean.m[j][0]);
      for (int i = 0; i < kStates; ++i) P_.m[j][i] = select(failed, P_.m[j][i], P.m[j][i]);
    }
    store(x_hat_, mean);
  }
  const BatchState& estimate() const override { return x_hat_; }

 private:
  /// unscented_deviations() of sim/estimators.hpp with the predictor's deviations: their
  /// mean shift and weighted spread about the centre point's image.
  void sigma_points(const LanePredictor::Step& step, const StateVec& x, const StateMat& S,
                    const StateVec& bu, StateVec& mean, StateMat& P) const {
    const SigmaPointWeights& w = weights_;
    const StateVec g0 = predictor_.predict(step, x, bu);
    StateVec deviations[2 * kStates];
    StateVec sum;
    for (int j = 0; j < kStates; ++j) sum.m[j][0] = splat(0.0);
    for (int i = 0; i < kStates; ++i) {
      StateVec offset;
      for (int j = 0; j < kStates; ++j) offset.m[j][0] = S.m[j][i];
      StateVec negative;
      for (int j = 0; j < kStates; ++j) negative.m[j][0] = -offset.m[j][0];
      deviations[2 * i] = predictor_.deviation(step, x, offset, bu);
      deviations[2 * i + 1] = predictor_.deviation(step, x, negative, bu);
      sum = sum + deviations[2 * i] + deviations[2 * i + 1];
    }
    const StateVec shift = splat(w.other) * sum;
    StateMat spread_sum;
    for (int i = 0; i < kStates; ++i)
      for (int j = 0; j < kStates; ++j) spread_sum.m[i][j] = splat(0.0);
    for (const StateVec& d : deviations) {
      const StateVec centred = d - shift;
      spread_sum = spread_sum + centred * transpose(centred);
    }
    mean = g0 + shift;
    P = (splat(w.covariance0) * shift) * transpose(shift) + splat(w.other) * spread_sum;
  }

  /// The closed form of the Euler map's sigma points (UnscentedKalmanFilter::predict()).
  void euler_sigma_points(const StateVec& x, const StateMat& S, const StateMat& A,
                          const StateVec& bu, Lane dt, StateVec& mean, StateMat& P) const {
    const SigmaPointWeights& w = weights_;
    const StateMat AS = A * S;
    StateVec sin_x, cos_x;
    sincos(x, sin_x, cos_x);
    StateMat odd, even;
    for (int i = 0; i < kStates; ++i)
      for (int j = 0; j < kStates; ++j) {
        Lane sin_s = splat(0.0), half_sin = splat(0.0);
        if (j >= i) {  // S is lower triangular: above its diagonal s = 0 in every lane
          Lane half_cos;
          lanes::sincos(splat(0.5) * S.m[j][i], half_sin, half_cos);
          sin_s = splat(2.0) * half_sin * half_cos;
        }
        const Lane a = model_.a.m[j][0];
        odd.m[j][i] = S.m[j][i] + dt * (AS.m[j][i] + a * cos_x.m[j][0] * sin_s);
        even.m[j][i] = splat(-2.0) * dt * a * sin_x.m[j][0] * half_sin * half_sin;
      }
    const StateVec center = x + dt * (A * x + bu + hadamard(model_.a, sin_x));
    StateVec shift;
    for (int j = 0; j < kStates; ++j) {
      Lane row = even.m[j][0];
      for (int i = 1; i < kStates; ++i) row += even.m[j][i];
      shift.m[j][0] = splat(2 * w.other) * row;
    }
    StateMat centred_even;
    for (int j = 0; j < kStates; ++j)
      for (int i = 0; i < kStates; ++i) centred_even.m[j][i] = even.m[j][i] - shift.m[j][0];
    mean = center + shift;
    P = (splat(w.covariance0) * shift) * transpose(shift) +
        splat(2 * w.other) * (odd * transpose(odd) + centred_even * transpose(centred_even));
  }

  LaneModel model_;
  LanePredictor predictor_;
  Selector C_;
  double dt_;
  UnscentedOptions options_;
  SigmaPointWeights weights_;
  StateMat Q_d_;
  BatchState x_hat_{};
  StateMat P_{};
};

class BatchDirect final : public BatchEstimator {
 public:
  BatchDirect(const OutputMatrix& C, double dt) : dt_(dt) {
    static_cast<void>(DirectEstimator(C, dt));  // validates as the reference does
    const Selector selector(C);
    for (int j = 0; j < kStates; ++j) measured_by_[j] = rate_of_[j] = -1;
    for (int row = 0; row < selector.p; ++row) measured_by_[selector.state[row]] = row;
    // State layout [θ1, θ̇1, θ2, θ̇2]: the rate of angle j is state j + 1.
    for (int angle : {0, 2})
      if (measured_by_[angle] >= 0 && measured_by_[angle + 1] < 0)
        rate_of_[angle + 1] = measured_by_[angle];
  }
  void reset(const BatchState& x_hat0, const BatchOutput& y0) override {
    x_hat_ = x_hat0;
    y_previous_ = y0;
  }
  void step(const LaneSchedule& /*rho*/, const Input& /*u*/, const BatchOutput& y_next) override {
    for (int j = 0; j < kStates; ++j) {
      const auto state = static_cast<std::size_t>(j);
      if (measured_by_[j] >= 0) {
        x_hat_[state] = y_next[static_cast<std::size_t>(measured_by_[j])];
      } else if (rate_of_[j] >= 0) {
        const auto row = static_cast<std::size_t>(rate_of_[j]);
        store(x_hat_[state], (load(y_next[row]) - load(y_previous_[row])) / splat(dt_));
      }
    }
    y_previous_ = y_next;
  }
  const BatchState& estimate() const override { return x_hat_; }

 private:
  double dt_;
  int measured_by_[kStates];
  int rate_of_[kStates];
  BatchOutput y_previous_{};
  BatchState x_hat_{};
};

}  // namespace

std::unique_ptr<BatchEstimator> make_batch_hinf(const NlpvModel& model, const OutputMatrix& C,
                                                const GainMatrix& L1, const GainMatrix& L2,
                                                double dt, Prediction prediction) {
  return std::make_unique<BatchHinf>(model, C, L1, L2, dt, prediction);
}
std::unique_ptr<BatchEstimator> make_batch_paper_ekf(const NlpvModel& model, const OutputMatrix& C,
                                                     double dt, const PaperEkfOptions& options) {
  return std::make_unique<BatchPaperEkf>(model, C, dt, options);
}
std::unique_ptr<BatchEstimator> make_batch_discrete_ekf(const NlpvModel& model,
                                                        const OutputMatrix& C, double dt,
                                                        const DiscreteFilterOptions& options) {
  return std::make_unique<BatchDiscreteEkf>(model, C, dt, options);
}
std::unique_ptr<BatchEstimator> make_batch_ukf(const NlpvModel& model, const OutputMatrix& C,
                                               double dt, const UnscentedOptions& options) {
  return std::make_unique<BatchUkf>(model, C, dt, options);
}
std::unique_ptr<BatchEstimator> make_batch_direct(const OutputMatrix& C, double dt) {
  return std::make_unique<BatchDirect>(C, dt);
}

// --- the nlpv plant -------------------------------------------------------------------

struct BatchNlpvPlant::Model {
  StateMat A1, A2, delta_A;
  Lane phase;
  StateVec a;
  InputMatrix B;
  bool torque;  ///< the input model drives rows 2 and 4 only
  bool time_varying;
  double frequency;

  /// A_true(ρ) per lane.
  StateMat A(double rho) const { return blend(A1, A2, splat(rho)); }
  /// f(t, x) = A_true(ρ)x + Bu + Φ(x) + S(ΔA(t)x + ω), with A_true(ρ) and Bu given.
  StateVec f(double t, const StateMat& A, const StateVec& x, const StateVec& bu,
             const StateVec& omega) const {
    StateVec out = A * x + bu + hadamard(a, sin(x));
    StateMat dA = delta_A;
    if (time_varying) dA = lanes::cos(splat(frequency * t) + phase) * delta_A;
    const StateVec extra = dA * x + omega;
    for (int j = 0; j < kStates; ++j)
      if (!torque || j == 1 || j == 3) out.m[j][0] += extra.m[j][0];
    return out;
  }
};

BatchNlpvPlant::BatchNlpvPlant(const std::array<NlpvModel, kLaneWidth>& truths,
                               const std::array<ModelUncertainty, kLaneWidth>& uncertainties,
                               Schedule rho, double dt, PlantIntegrator integrator)
    : model_(std::make_unique<Model>()), rho_(std::move(rho)), dt_(dt), integrator_(integrator) {
  if (!(dt > 0)) throw std::invalid_argument("plant dt must be > 0");
  Model& m = *model_;
  for (int lane = 0; lane < kLaneWidth; ++lane) {
    const auto l = static_cast<std::size_t>(lane);
    for (int i = 0; i < kStates; ++i)
      for (int j = 0; j < kStates; ++j) {
        m.A1.m[i][j][lane] = truths[l].A1(i, j);
        m.A2.m[i][j][lane] = truths[l].A2(i, j);
        m.delta_A.m[i][j][lane] = uncertainties[l].delta_A(i, j);
      }
    m.phase[lane] = uncertainties[l].phase;
  }
  // What the lanes share must agree: a lane with its own B, Φ or ΔA(t) law is a misuse.
  for (std::size_t l = 1; l < truths.size(); ++l)
    if (truths[l].B != truths[0].B || truths[l].phi_gain != truths[0].phi_gain ||
        truths[l].input != truths[0].input ||
        uncertainties[l].time_varying != uncertainties[0].time_varying ||
        uncertainties[l].frequency != uncertainties[0].frequency)
      throw std::invalid_argument(
          "BatchNlpvPlant: the lanes' B, phi gain, input model and ΔA time variation must agree");
  m.a = splat<kStates, 1>(truths[0].phi_weights());
  m.B = truths[0].B;
  m.torque = truths[0].input == InputModel::Torque;
  m.time_varying = uncertainties[0].time_varying;
  m.frequency = uncertainties[0].frequency;
}

BatchNlpvPlant::~BatchNlpvPlant() = default;

void BatchNlpvPlant::reset(const BatchState& x0, double t0) {
  x_ = x0;
  t_ = t0;
}

const BatchState& BatchNlpvPlant::step(const Input& u, const BatchState& omega_lanes) {
  const Model& m = *model_;
  const StateVec bu = input_term(m.B, u);
  const StateVec omega = load(omega_lanes);
  StateVec x = load(x_);
  if (integrator_ == PlantIntegrator::Euler) {
    x = x + splat(dt_) * m.f(t_, m.A(rho_(t_)), x, bu, omega);
  } else {
    const double h = dt_;
    const StateMat A_mid = m.A(rho_(t_ + h / 2));  // the two middle stages share ρ
    const StateVec k1 = m.f(t_, m.A(rho_(t_)), x, bu, omega);
    const StateVec k2 = m.f(t_ + h / 2, A_mid, x + splat(h / 2) * k1, bu, omega);
    const StateVec k3 = m.f(t_ + h / 2, A_mid, x + splat(h / 2) * k2, bu, omega);
    const StateVec k4 = m.f(t_ + h, m.A(rho_(t_ + h)), x + splat(h) * k3, bu, omega);
    x = x + splat(h / 6) * (k1 + splat(2.0) * k2 + splat(2.0) * k3 + k4);
  }
  store(x_, x);
  t_ += dt_;
  return x_;
}

BatchState BatchNlpvPlant::disturbance(const NlpvModel& nominal, const Lanes& rho_lanes,
                                       const Input& u, const BatchState& omega) const {
  const Model& m = *model_;
  const StateVec x = load(x_);
  const StateVec bu = input_term(m.B, u);
  const LaneModel model(nominal);
  const StateVec nominal_f = blend(model.A1, model.A2, load(rho_lanes)) * x +
                             input_term(model.B, u) + hadamard(model.a, sin(x));
  BatchState out;
  store(out, m.f(t_, m.A(rho_(t_)), x, bu, load(omega)) - nominal_f);
  return out;
}

}  // namespace hinfmc::sim
