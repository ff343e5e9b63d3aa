#include "hinfmc/model/design.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <tuple>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/sim/arm.hpp"
#include "hinfmc/sim/arm_closed_form.hpp"
#include "hinfmc/synthesis/lipschitz.hpp"
#include "hinfmc/vocabulary/number_format.hpp"

namespace hinfmc::study {

namespace {

constexpr double kPi = 3.14159265358979323846;

synthesis::BoxDomain state_box() {
  synthesis::BoxDomain box;
  box.lower = Eigen::Vector4d(-kPi, -10, -kPi, -10);
  box.upper = -box.lower;
  return box;
}

}  // namespace

std::vector<sim::StateMatrix> nominal_vertices(const Config& config) {
  if (!config.user_vertices.empty()) return config.user_vertices;
  sim::Arm arm(config.arm);
  std::vector<sim::StateMatrix> vertices;
  for (const Eigen::Vector2d& q : config.operating_points) vertices.push_back(arm.linearize(q).A);
  return vertices;
}

LipschitzReport estimate_lipschitz(const Config& config, double phi_gain) {
  LipschitzReport report;
  synthesis::Sampling sampling;
  sampling.samples = 400;
  sampling.seed = 2026;
  const synthesis::BoxDomain box = state_box();
  const synthesis::VectorField phi = [phi_gain](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return phi_gain * x.array().sin();
  };
  const synthesis::MatrixField phi_jacobian =
      [phi_gain](const Eigen::VectorXd& x) -> Eigen::MatrixXd {
    return (phi_gain * x.array().cos()).matrix().asDiagonal();
  };
  report.phi_pairwise = synthesis::lipschitz_pairwise(phi, box, sampling);
  synthesis::Sampling grid;
  grid.scheme = synthesis::Sampling::Scheme::Grid;
  grid.points_per_axis = 5;  // includes x = 0, where |cos| = 1
  report.phi_jacobian = synthesis::lipschitz_jacobian(phi_jacobian, box, grid);

  // The arm's own nonlinearity about the first vertex: f(x, τ*) − A₁(x − x*).
  sim::Arm arm(config.arm);
  const Eigen::Vector2d q1 = config.operating_points.front();
  const sim::Linearization lin = arm.linearize(q1);
  const Eigen::Vector4d x_star(q1[0], 0, q1[1], 0);
  const synthesis::VectorField remainder = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    const Eigen::Vector4d state = x;
    return arm.derivative(state, lin.tau) - lin.A * (state - x_star);
  };
  synthesis::BoxDomain arm_box;
  arm_box.lower = Eigen::Vector4d(-kPi / 2, -3, -kPi / 2, -3) + x_star;
  arm_box.upper = Eigen::Vector4d(kPi / 2, 3, kPi / 2, 3) + x_star;
  synthesis::Sampling arm_sampling = sampling;
  arm_sampling.samples = 200;
  report.arm_pairwise = synthesis::lipschitz_pairwise(remainder, arm_box, arm_sampling);
  report.arm_jacobian = synthesis::lipschitz_jacobian(remainder, arm_box, arm_sampling, 1e-5);

  // L_φ by eq. (29): A(x) = the arm linearized at configuration (θ1, θ2) of x, A0 = A₁.
  auto A_of_x = [&](const Eigen::VectorXd& x) -> Eigen::MatrixXd {
    return arm.linearize(Eigen::Vector2d(x[0], x[2])).A;
  };
  synthesis::Sampling few = sampling;
  few.samples = 50;
  report.L_phi_eq29 = synthesis::uncertainty_bound_eq29(A_of_x, lin.A, arm_box, few);
  // The meaningful bound: ‖A(payload) − A(nominal)‖₂ over payloads, worst vertex.
  synthesis::BoxDomain payloads;
  payloads.lower = Eigen::VectorXd::Constant(1, config.uncertainty.payload_min);
  payloads.upper = Eigen::VectorXd::Constant(
      1, std::max(config.uncertainty.payload_max, config.uncertainty.payload_min + 1e-9));
  synthesis::Sampling payload_grid;
  payload_grid.scheme = synthesis::Sampling::Scheme::Grid;
  payload_grid.points_per_axis = 11;
  for (const Eigen::Vector2d& q : config.operating_points) {
    const Eigen::Matrix4d nominal = arm.linearize(q).A;
    sim::Arm varied(config.arm);
    auto A_of_payload = [&](const Eigen::VectorXd& payload) -> Eigen::MatrixXd {
      varied.set_payload(payload[0]);
      return varied.linearize(q).A;
    };
    report.L_phi_spectral = std::max(
        report.L_phi_spectral,
        synthesis::uncertainty_bound_spectral(A_of_payload, nominal, payloads, payload_grid));
  }
  return report;
}

nlohmann::json to_json(const LipschitzReport& r) {
  return {{"phi", {{"pairwise_eq26", r.phi_pairwise}, {"jacobian_norm", r.phi_jacobian}}},
          {"arm_remainder",
           {{"pairwise_eq26", r.arm_pairwise},
            {"jacobian_norm", r.arm_jacobian},
            {"about", "f(x, tau*) - A1 (x - x1*) over |dtheta| <= pi/2, |dtheta_dot| <= 3"}}},
          {"L_phi",
           {{"eq29_as_printed", r.L_phi_eq29},
            {"spectral_payload", r.L_phi_spectral},
            {"note",
             "eq. (29) divides a Frobenius matrix norm by a state norm; the spectral "
             "bound max ||A(payload) - A(nominal)||_2 is the meaningful one"}}}};
}

synthesis::SynthesisProblem make_problem(const Config& config, Measurement measurement,
                                         double phi_gain) {
  const SynthesisSettings& s = config.synthesis;
  synthesis::SynthesisProblem problem;
  for (const sim::StateMatrix& A : nominal_vertices(config)) problem.A.push_back(A);
  problem.C = output_matrix(measurement);
  problem.L_f = s.L_f ? *s.L_f : std::abs(phi_gain);  // exact for a·sin(x) (tested)
  problem.L_phi = s.L_phi;
  problem.formulation = s.formulation;
  if (s.disk) {
    synthesis::DiskRegion disk;
    disk.dt = s.dt;
    disk.r = s.disk_radius / s.dt;
    problem.disk = disk;
  }
  problem.alpha = s.alpha;
  if (s.structured) {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(4, 2);
    G(1, 0) = 1;
    G(3, 1) = 1;
    problem.G = G;
  }
  problem.Q = s.Q;
  problem.P_at_least_identity = s.P_at_least_identity;
  problem.kappa = s.kappa;
  problem.noise_weight = s.noise_weight;
  return problem;
}

namespace {

/// ‖X‖_N = ‖N^½ X N^−½‖₂ for a symmetric positive definite N.
class WeightedNorm {
 public:
  explicit WeightedNorm(const Eigen::MatrixXd& N) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(N);
    root_ = eigen.operatorSqrt();
    inverse_root_ = eigen.operatorInverseSqrt();
  }
  double operator()(const Eigen::MatrixXd& X) const {
    return Eigen::JacobiSVD<Eigen::MatrixXd>(root_ * X * inverse_root_).singularValues()[0];
  }

 private:
  Eigen::MatrixXd root_, inverse_root_;
};

/// The solution N of MᵀNM − N = −I (a Lyapunov function of x ↦ Mx), or nothing when M is not
/// Schur stable or the solution is not positive definite. vec(N) = (I − Mᵀ⊗Mᵀ)⁻¹ vec(I).
std::optional<Eigen::MatrixXd> discrete_lyapunov(const Eigen::MatrixXd& M) {
  const Eigen::Index n = M.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Identity(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) K.block(i * n, j * n, n, n) -= M(j, i) * M.transpose();
  const Eigen::VectorXd identity =
      Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd::Identity(n, n).eval().data(), n * n);
  const Eigen::VectorXd solution = K.fullPivLu().solve(identity);
  Eigen::MatrixXd N = Eigen::Map<const Eigen::MatrixXd>(solution.data(), n, n);
  N = 0.5 * (N + N.transpose()).eval();
  if (!N.allFinite() ||
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(N).eigenvalues().minCoeff() <= 0)
    return std::nullopt;
  return N;
}

}  // namespace

CurrentFormBound current_form_bound(const std::vector<Eigen::MatrixXd>& A, const Eigen::MatrixXd& C,
                                    const std::vector<Eigen::MatrixXd>& L, const Eigen::MatrixXd& P,
                                    double dt, double L_f) {
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(C.cols(), C.cols());
  // The nonlinear part: e⁺ = M(ρ)e + Δt G(ρ)δ + (noise), G = I − ΔtL(ρ)C, ‖δ‖₂ <= L_f‖e‖₂,
  // so in the norm of N the factor grows by Δt L_f √cond(N) max_ρ ‖G(ρ)‖_N (G affine in ρ).
  auto nonlinear_term = [&](const Eigen::MatrixXd& N, const WeightedNorm& norm) {
    const Eigen::VectorXd eigenvalues =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(N).eigenvalues();
    double G = 0;
    for (const Eigen::MatrixXd& Li : L) G = std::max(G, norm(I - dt * Li * C));
    return dt * L_f * std::sqrt(eigenvalues.maxCoeff() / eigenvalues.minCoeff()) * G;
  };
  const WeightedNorm norm_P(P);
  // Any number of vertices: M(ρ) = I + Δt(A − LC) − Δt²LCA, each part bounded at the
  // vertices (an affine or bilinear function of ρ, and a norm is convex).
  double euler = 0, injection = 0, model = 0;
  for (std::size_t i = 0; i < A.size(); ++i) {
    euler = std::max(euler, norm_P(I + dt * (A[i] - L[i] * C)));
    injection = std::max(injection, norm_P(L[i] * C));
    model = std::max(model, norm_P(A[i]));
  }
  CurrentFormBound best{euler + dt * dt * injection * model + nonlinear_term(P, norm_P),
                        "P (vertex bound)"};
  if (A.size() != 2) return best;
  // Two vertices: M(ρ) = (G₀ + ρG₁)(H₀ + ρH₁) = M₀ + ρM₁ + ρ²M₂ on ρ ∈ [0, 1]. On a grid of
  // spacing h every ρ is within h/2 of a node, and ‖M′(ρ)‖ <= ‖M₁‖ + 2‖M₂‖, so
  // max_ρ ‖M(ρ)‖ <= max over the nodes + (h/2)(‖M₁‖ + 2‖M₂‖), in any fixed norm. The norms
  // tried: the LMI's P, and the discrete Lyapunov functions of M(0), M(½), M(1) and of their
  // sum; any one below 1 is a common norm in which every M(ρ) contracts.
  const Eigen::MatrixXd G0 = I - dt * L[0] * C, G1 = -dt * (L[1] - L[0]) * C;
  const Eigen::MatrixXd H0 = I + dt * A[0], H1 = dt * (A[1] - A[0]);
  const Eigen::MatrixXd M0 = G0 * H0, M1 = G1 * H0 + G0 * H1, M2 = G1 * H1;
  auto M = [&](double rho) { return Eigen::MatrixXd(M0 + rho * M1 + rho * rho * M2); };
  std::vector<std::pair<Eigen::MatrixXd, std::string>> norms{{P, "P"}};
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(I.rows(), I.cols());
  bool all = true;
  for (const auto& [rho, name] :
       {std::pair{0.0, "0"}, std::pair{0.5, "1/2"}, std::pair{1.0, "1"}}) {
    if (const auto N = discrete_lyapunov(M(rho))) {
      norms.emplace_back(*N, std::string("Lyapunov of M(") + name + ")");
      sum += *N;
    } else {
      all = false;
    }
  }
  if (all) norms.emplace_back(sum, "Lyapunov of M(0) + M(1/2) + M(1)");
  constexpr int kIntervals = 1000;
  for (const auto& [N, name] : norms) {
    const WeightedNorm norm(N);
    const double extra = nonlinear_term(N, norm) + 0.5 / kIntervals * (norm(M1) + 2 * norm(M2));
    double largest = 0;
    for (int k = 0; k <= kIntervals && largest + extra < best.value; ++k)
      largest = std::max(largest, norm(M(double(k) / kIntervals)));
    if (largest + extra < best.value) best = {largest + extra, name};
  }
  return best;
}

std::string synthesis_origin(const Config& config, const synthesis::SynthesisProblem& problem,
                             Measurement measurement) {
  std::string text = config.source + ": [synthesis] " + synthesis::to_string(problem.formulation) +
                     ", measure = " + to_string(measurement) +
                     ", L_f = " + setting_text(problem.L_f) +
                     ", L_phi = " + setting_text(problem.L_phi);
  if (problem.disk)
    text += ", disk_radius = " + setting_text(problem.disk->radius() * problem.disk->dt);
  else
    text += ", no disk";
  text += ", alpha = " + setting_text(problem.alpha);
  if (problem.formulation == synthesis::Formulation::BoundedReal)
    text += ", noise_weight = " + setting_text(problem.noise_weight);
  return text;
}

DesignedObserver design_observer(const Config& config, Measurement measurement, double phi_gain) {
  const synthesis::SynthesisProblem problem = make_problem(config, measurement, phi_gain);
  DesignedObserver designed;
  designed.L_f = problem.L_f;
  designed.result = synthesis::synthesize(problem);
  const synthesis::SynthesisResult& result = designed.result;
  if (result.solver.status == synthesis::SolverStatus::InvalidProblem)
    throw InputError(synthesis_origin(config, problem, measurement) +
                     ": synthesis problem rejected: " + result.solver.reason);
  if (!result.certified())
    throw SynthesisFailure(
        synthesis_origin(config, problem, measurement) + ": no certified observer gains (" +
        synthesis::to_string(result.solver.status) + "): " + result.solver.reason);
  designed.L1 = result.gains()[0];
  designed.L2 = result.gains()[std::min<std::size_t>(1, result.gains().size() - 1)];
  designed.gamma = result.gamma;
  if (problem.disk) {
    const CurrentFormBound bound = current_form_bound(problem.A, problem.C, result.gains(),
                                                      result.P, problem.disk->dt, problem.L_f);
    designed.current_form_bound = bound.value;
    designed.current_form_norm = bound.norm;
  } else {
    designed.current_form_bound = std::numeric_limits<double>::quiet_NaN();
  }
  return designed;
}

DesignedObserver vertices_only(const Config& config) {
  DesignedObserver observer;
  for (const sim::StateMatrix& A : nominal_vertices(config)) observer.result.problem.A.push_back(A);
  return observer;
}

bool runs_hinf(const Config& config) {
  const auto& e = config.campaign.estimators;
  return std::find(e.begin(), e.end(), vocabulary::EstimatorId::Hinf) != e.end();
}

TrialSetup make_trial_setup(const Config& config, const Scenario& scenario, PlantKind plant,
                            const DesignedObserver& observer,
                            std::optional<Measurement> measurement) {
  if (config.operating_points.size() != 2)
    throw InputError(config.source +
                     ": [polytope] operating_points: trials schedule two "
                     "vertices with rho(t); expected exactly 2 points");
  TrialSetup setup;
  setup.scenario = scenario;
  // The gains are certified for this C (one design per measurement configuration).
  setup.scenario.measurement = measurement.value_or(config.synthesis.measurement);
  setup.certified_L_phi =
      observer.result.certified() ? observer.result.problem.L_phi : config.synthesis.L_phi;
  setup.plant = plant;
  setup.nominal_arm = config.arm;
  setup.operating_points = {config.operating_points[0], config.operating_points[1]};
  // The vertices the gains were certified for (no second linearization of the arm).
  setup.A1 = observer.result.problem.A[0];
  setup.A2 = observer.result.problem.A[1];
  setup.vertices_from_arm = config.user_vertices.empty();
  setup.L1 = observer.L1;
  setup.L2 = observer.L2;
  setup.gamma = observer.gamma;
  setup.noise_weight = observer.result.problem.noise_weight;
  // ω reaches the multibody arm, and a torque-input nlpv plant, on the acceleration rows only.
  const ProcessNoiseEntry entry =
      plant == PlantKind::Multibody || scenario.input_model == sim::InputModel::Torque
          ? ProcessNoiseEntry::Accelerations
          : ProcessNoiseEntry::EveryState;
  // Every estimator's settings resolved for this scenario; a tuned value stays NaN until
  // calibrate() replaces the plan.
  // The prediction that matches the plant: the nlpv plant's own integrator; RK4 for the
  // multibody arm (sim/prediction.hpp).
  const sim::Prediction plant_prediction =
      plant == PlantKind::Nlpv && config.nlpv_integrator == sim::PlantIntegrator::Euler
          ? sim::Prediction::Euler
          : sim::Prediction::Rk4;
  setup.plans =
      resolve_plans(config.estimator_settings, scenario_noise(scenario, entry, plant_prediction));
  setup.estimators = config.campaign.estimators;
  setup.nlpv_integrator = config.nlpv_integrator;
  setup.multibody = config.multibody;
  setup.uncertainty = config.uncertainty;
  setup.noise = config.noise;
  std::tie(setup.tuning_payload_lo, setup.tuning_payload_hi) =
      payload_range(config.tuning_uncertainty(scenario));
  setup.divergence_threshold = config.divergence_threshold;
  setup.metrics = config.metrics;
  if (!same_step(scenario.dt, config.synthesis.dt)) {
    const auto [dt, design_dt] = setting_texts(scenario.dt, config.synthesis.dt);
    throw InputError("scenario " + scenario.name + ": dt = " + dt +
                     " differs from [synthesis] dt = " + design_dt +
                     "; the observer gains are certified for one step");
  }
  return setup;
}

std::pair<double, double> payload_range(const UncertaintyModel& uncertainty) {
  if (uncertainty.payload == UncertaintyModel::Payload::Fixed)
    return {uncertainty.payload_mean, uncertainty.payload_mean};
  return {uncertainty.payload_min, uncertainty.payload_max};
}

double payload_L_phi(const Config& config, double lo, double hi) {
  double worst = 0;
  if (config.user_vertices.empty()) {
    const std::vector<sim::StateMatrix> nominal = nominal_vertices(config);
    constexpr int kGrid = 65;
    for (int g = 0; g < kGrid; ++g) {
      sim::ArmParameters arm = config.arm;
      arm.payload = lo + (hi - lo) * g / (kGrid - 1);
      const sim::ClosedFormArm closed_form(arm);
      for (std::size_t i = 0; i < nominal.size(); ++i) {
        const sim::StateMatrix difference =
            closed_form.linearize_at_rest(config.operating_points[i]).A - nominal[i];
        worst = std::max(worst, Eigen::JacobiSVD<sim::StateMatrix>(difference).singularValues()[0]);
      }
    }
  }
  return worst + config.uncertainty.delta_a_bound;
}

double bisect_largest(const std::function<bool(double)>& feasible, double tolerance) {
  if (feasible(1.0)) return 1.0;
  double good = 0, bad = 1;  // feasible(good) is the caller's premise
  while (bad - good > tolerance) {
    const double middle = 0.5 * (good + bad);
    (feasible(middle) ? good : bad) = middle;
  }
  return good;
}

CertifiedRegion certified_region(const Config& config, Measurement measurement, double phi_gain,
                                 double relative_tolerance) {
  CertifiedRegion region;
  const std::pair<double, double> range = payload_range(config.uncertainty);
  region.payload_lo = range.first;
  region.payload_hi = range.second;
  if (config.synthesis.formulation != synthesis::Formulation::Paper) {
    region.depends_on_L_phi = false;
    region.note =
        "the bounded-real LMI takes dA x as a disturbance: its gamma holds for any dA, so no L_phi "
        "bounds the certificate (L_phi only declares the set coverage is judged against); use "
        "--formulation paper for the L_phi^2 R term of LMI (21)";
    return region;
  }
  auto certified = [&](double L_phi) {
    Config at = config;
    at.synthesis.L_phi = L_phi;
    at.synthesis.L_phi_from_payload = false;
    const synthesis::SynthesisResult result =
        synthesis::synthesize(make_problem(at, measurement, phi_gain));
    const bool ok = result.certified();
    region.steps.push_back(
        {L_phi, ok, ok ? result.gamma : std::nan(""), synthesis::to_string(result.solver.status)});
    if (ok && L_phi >= region.max_L_phi) {
      region.max_L_phi = L_phi;
      region.gamma = result.gamma;
      region.found = true;
    }
    return ok;
  };
  constexpr double kLowest = 1e-6, kHighest = 1e4;
  double good = 0, bad = 0;
  double L = std::max(config.synthesis.L_phi, 1e-3);
  if (certified(L)) {
    good = L;
    while (good < kHighest && certified(std::min(2 * good, kHighest)))
      good = std::min(2 * good, kHighest);
    bad = good < kHighest ? std::min(2 * good, kHighest) : 0;
    region.at_search_limit = good >= kHighest;
  } else {
    bad = L;
    while (bad / 2 >= kLowest && !certified(bad / 2)) bad /= 2;
    if (bad / 2 >= kLowest) good = bad / 2;
  }
  if (good > 0 && bad > good)
    while ((bad - good) > relative_tolerance * good) {
      const double middle = 0.5 * (good + bad);
      (certified(middle) ? good : bad) = middle;
    }
  if (!region.found) {
    region.note = "no L_phi >= 1e-6 is certified";
    return region;
  }
  const double lo = region.payload_lo, hi = region.payload_hi;
  const double centre = std::clamp(config.arm.payload, lo, hi);
  auto interval = [&](double s) {
    return std::make_pair(centre - s * (centre - lo), centre + s * (hi - centre));
  };
  if (payload_L_phi(config, centre, centre) > region.max_L_phi) {
    region.note = "the ΔA bound alone exceeds the largest certified L_phi: no payload interval";
    region.covered_lo = region.covered_hi = std::nan("");
    return region;
  }
  const double s = bisect_largest(
      [&](double t) {
        const auto [a, b] = interval(t);
        return payload_L_phi(config, a, b) <= region.max_L_phi;
      },
      1e-3);
  std::tie(region.covered_lo, region.covered_hi) = interval(s);
  region.covers_range = s == 1.0;
  region.note = "L_phi enters LMI (21) through the L_phi^2 R term";
  return region;
}

DesignedObserver design_for_payload(const Config& config, Measurement measurement, double phi_gain,
                                    PayloadCertificate& certificate) {
  // Plain names, not a structured binding: the lambdas below capture them (C++17).
  const std::pair<double, double> range = payload_range(config.uncertainty);
  const double lo = range.first, hi = range.second;
  certificate.payload_lo = lo;
  certificate.payload_hi = hi;
  certificate.wanted_L_phi = payload_L_phi(config, lo, hi);
  certificate.formulation_note =
      config.synthesis.formulation == synthesis::Formulation::Paper
          ? "L_phi enters LMI (21) through the L_phi^2 R term"
          : "the bounded-real LMI takes dA x as a disturbance: its gamma holds for any dA, and "
            "L_phi only declares the set the coverage is judged against";
  // The intervals shrink toward the nominal payload (where the payload moves no vertex):
  // s = 1 is the campaign's range, s = 0 the nominal payload alone (L_φ = the ΔA bound).
  const double centre = std::clamp(config.arm.payload, lo, hi);
  auto interval = [&](double s) {
    return std::make_pair(centre - s * (centre - lo), centre + s * (hi - centre));
  };
  std::optional<DesignedObserver> best;
  auto feasible = [&](double s) {
    const auto [a, b] = interval(s);
    Config at = config;
    at.synthesis.L_phi = payload_L_phi(config, a, b);
    at.synthesis.L_phi_from_payload = false;
    try {
      best = design_observer(at, measurement, phi_gain);
      certificate.certified_L_phi = at.synthesis.L_phi;
      return true;
    } catch (const SynthesisFailure&) {
      return false;
    }
  };
  if (!feasible(0.0))
    throw SynthesisFailure("L_phi = \"payload\": not even the nominal payload (" +
                           setting_text(centre) +
                           " kg, L_phi = " + setting_text(payload_L_phi(config, centre, centre)) +
                           ") can be certified");
  // The last call that succeeded was at the returned s (bisection moves its lower end only
  // on success), so `best` and certified_L_phi belong to it.
  const double s = bisect_largest(feasible, 0.01);
  certificate.feasible = s == 1.0;
  std::tie(certificate.certified_lo, certificate.certified_hi) = interval(s);
  return *best;
}

}  // namespace hinfmc::study
