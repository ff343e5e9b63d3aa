#include "study/trial.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "sim/arm_closed_form.hpp"
#include "study/errors.hpp"
#include "study/random_stream.hpp"
#include "study/setting_names.hpp"

namespace hinfmc::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwoPi = 6.283185307179586476925286766559;

double sample_payload(const UncertaintyModel& u, RandomStream& stream) {
  switch (u.payload) {
    case UncertaintyModel::Payload::Fixed:
      return u.payload_mean;
    case UncertaintyModel::Payload::Uniform:
      return stream.uniform(u.payload_min, u.payload_max);
    case UncertaintyModel::Payload::TruncatedNormal:
      // Rejection keeps the exact truncated law; the bounds were validated to hold mass.
      for (int attempt = 0; attempt < 10000; ++attempt) {
        const double value = u.payload_mean + u.payload_std * stream.normal();
        if (value >= u.payload_min && value <= u.payload_max) return value;
      }
      return std::clamp(u.payload_mean, u.payload_min, u.payload_max);
  }
  return u.payload_mean;
}

sim::ArmParameters perturb_links(sim::ArmParameters arm, const UncertaintyModel& u,
                                 RandomStream& stream) {
  for (int i = 0; i < 2; ++i) {
    const double mass_scale = 1.0 + u.link_mass_percent / 100.0 * stream.uniform(-1, 1);
    const double length_scale = 1.0 + u.link_length_percent / 100.0 * stream.uniform(-1, 1);
    arm.link_mass[i] *= mass_scale;
    arm.inertia_about_com[i] *= mass_scale * length_scale * length_scale;
    arm.link_length[i] *= length_scale;
    arm.com[i] *= length_scale;
  }
  return arm;
}

sim::ModelUncertainty sample_delta_a(const UncertaintyModel& u, RandomStream& stream) {
  sim::ModelUncertainty delta;
  if (u.delta_a_bound <= 0) return delta;
  sim::StateMatrix G;
  for (int i = 0; i < sim::kStates; ++i)
    for (int j = 0; j < sim::kStates; ++j) G(i, j) = stream.normal();
  const double norm = Eigen::JacobiSVD<sim::StateMatrix>(G).singularValues()[0];
  delta.delta_A = (stream.uniform() * u.delta_a_bound / norm) * G;
  delta.time_varying = u.delta_a_time_varying;
  delta.frequency = u.delta_a_frequency;
  delta.phase = kTwoPi * stream.uniform();
  return delta;
}

/// ρ from measured angles: their projection on the segment from vertex point 1 to 2.
double measured_rho(const TrialSetup& setup, const sim::Output& y) {
  const sim::Vector2d q = setup.scenario.measurement == Measurement::Full
                              ? sim::Vector2d(y[0], y[2])
                              : sim::Vector2d(y[0], y[1]);
  const sim::Vector2d span = setup.operating_points[1] - setup.operating_points[0];
  const double along = (q - setup.operating_points[0]).dot(span) / span.squaredNorm();
  return std::clamp(along, 0.0, 1.0);
}

bool same_arm(const sim::ArmParameters& a, const sim::ArmParameters& b) {
  return a.link_mass == b.link_mass && a.link_length == b.link_length && a.com == b.com &&
         a.inertia_about_com == b.inertia_about_com && a.friction == b.friction &&
         a.payload == b.payload && a.gravity == b.gravity;
}

bool exploded(const sim::State& x, double threshold) {
  return !x.allFinite() || x.cwiseAbs().maxCoeff() > threshold;
}

/// The failure reason of a trial whose true state left |x_j| <= threshold. It names the
/// state and whether it started outside, not the time or value, so that the summary groups
/// the trials of one cause under one reason.
std::string plant_left_envelope(const sim::State& x, double t, double threshold) {
  int j = 0;
  for (int i = 0; i < sim::kStates; ++i)
    if (!std::isfinite(x[i]) || std::abs(x[i]) > threshold) {
      j = i;
      break;
    }
  return std::string(t == 0 ? "the plant starts outside its envelope"
                            : "the plant left its envelope") +
         ": |x" + std::to_string(j + 1) + "| > divergence_threshold = " + setting_text(threshold) +
         " (the true state, not an estimator; check the ΔA bound, dt, the input and x0)";
}

}  // namespace

void UncertaintyModel::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& expected) {
    throw InvalidSetting(field, setting_text(value), expected);
  };
  if (!(payload_min >= 0)) fail("payload_min", payload_min, "a mass >= 0 kg");
  if (!(payload_max >= payload_min)) fail("payload_max", payload_max, "payload_max >= payload_min");
  if (!(payload_mean >= 0)) fail("payload_mean", payload_mean, "a mass >= 0 kg");
  if (!(payload_std > 0)) fail("payload_std", payload_std, "a standard deviation > 0 kg");
  if (payload == Payload::TruncatedNormal && (payload_mean < payload_min - 3 * payload_std ||
                                              payload_mean > payload_max + 3 * payload_std))
    fail("payload_mean", payload_mean,
         "the truncated normal to have mass in [payload_min, payload_max]");
  if (!(delta_a_bound >= 0)) fail("delta_a_bound", delta_a_bound, "a norm bound >= 0");
  if (!(delta_a_frequency > 0))
    fail("delta_a_frequency", delta_a_frequency, "a frequency > 0 rad/s");
  if (!(link_mass_percent >= 0 && link_mass_percent < 100))
    fail("link_mass_percent", link_mass_percent, "0 <= percent < 100");
  if (!(link_length_percent >= 0 && link_length_percent < 100))
    fail("link_length_percent", link_length_percent, "0 <= percent < 100");
}

PlantKind parse_plant(const std::string& text) {
  return kPlantNames.parse(text, "plant");
}

std::string to_string(PlantKind plant) {
  return kPlantNames.name(plant);
}

const EstimatorOutcome* TrialResult::outcome(vocabulary::EstimatorId estimator) const {
  for (const EstimatorOutcome& o : outcomes)
    if (o.estimator == estimator) return &o;
  return nullptr;
}

sim::NlpvModel TrialSetup::nominal_model() const {
  sim::NlpvModel model;
  model.A1 = A1;
  model.A2 = A2;
  model.B = sim::driven_input_rows(scenario.input_model, scenario.B);
  model.phi_gain = scenario.phi_gain;
  model.input = scenario.input_model;
  return model;
}

std::unique_ptr<sim::Estimator> make_estimator(const TrialSetup& setup,
                                               vocabulary::EstimatorId id) {
  const Scenario& scenario = setup.scenario;
  const sim::OutputMatrix C = output_matrix(scenario.measurement);
  switch (id) {
    case vocabulary::EstimatorId::Hinf:
      return std::make_unique<sim::HinfObserver>(setup.nominal_model(), C, setup.L1, setup.L2,
                                                 scenario.dt);
    case vocabulary::EstimatorId::Ekf:
      if (setup.ekf_variant == EkfVariant::Paper)
        return std::make_unique<sim::PaperExtendedKalmanFilter>(setup.nominal_model(), C,
                                                                scenario.dt, setup.paper_ekf);
      return std::make_unique<sim::DiscreteExtendedKalmanFilter>(setup.nominal_model(), C,
                                                                 scenario.dt, setup.ekf);
    case vocabulary::EstimatorId::Ukf:
      return std::make_unique<sim::UnscentedKalmanFilter>(setup.nominal_model(), C, scenario.dt,
                                                          setup.ukf);
    case vocabulary::EstimatorId::Direct:
      return std::make_unique<sim::DirectEstimator>(C, scenario.dt);
  }
  throw std::logic_error("make_estimator: an estimator without a construction");
}

namespace {

/// The trial loop of run_trial() for any estimators: `ids`, when given, names them (for the
/// outcomes and the sample sink); `hinf` (or nullptr) is the one whose L2 gain is tracked.
TrialResult simulate(const TrialSetup& setup, std::uint64_t seed, std::uint64_t index,
                     TrialWorkspace& workspace,
                     const std::vector<std::unique_ptr<sim::Estimator>>& estimators,
                     const std::vector<vocabulary::EstimatorId>* ids, const sim::Estimator* hinf,
                     const SampleSink& sink, const TrialOverride* override) {
  const Scenario& scenario = setup.scenario;
  const sim::State x_hat0 = override && override->x_hat0 ? *override->x_hat0 : scenario.x_hat0;
  TrialResult result;
  result.seed = seed;
  result.index = index;

  RandomStream payload_stream(seed, index, Stream::Payload);
  RandomStream link_stream(seed, index, Stream::LinkPerturbation);
  RandomStream delta_stream(seed, index, Stream::DeltaA);
  RandomStream process_stream(seed, index, Stream::ProcessNoise);
  RandomStream measurement_stream(seed, index, Stream::MeasurementNoise);

  sim::ArmParameters true_arm = perturb_links(setup.nominal_arm, setup.uncertainty, link_stream);
  true_arm.payload = sample_payload(setup.uncertainty, payload_stream);
  sim::ModelUncertainty delta = sample_delta_a(setup.uncertainty, delta_stream);
  if (override) {
    if (override->payload) true_arm.payload = *override->payload;
    if (override->delta_a) {
      // A ΔA chosen where none is sampled (bound 0) keeps the configured time variation.
      if (setup.uncertainty.delta_a_bound <= 0) {
        delta.time_varying = setup.uncertainty.delta_a_time_varying;
        delta.frequency = setup.uncertainty.delta_a_frequency;
      }
      delta.delta_A = *override->delta_a;
    }
  }
  result.payload = true_arm.payload;
  result.delta_a_norm = delta.delta_A.isZero(0.0)
                            ? 0.0
                            : Eigen::JacobiSVD<sim::StateMatrix>(delta.delta_A).singularValues()[0];

  const sim::NlpvModel nominal = setup.nominal_model();
  // The true vertices: the perturbed arm linearized at the operating points. The exact
  // closed-form Jacobian (checked against Simbody's linearization in tests/sim) is used for
  // speed; an unperturbed arm keeps the nominal (Simbody) vertices bit for bit. The nlpv
  // plant runs on them; for both plants they measure the model error the certificate sees.
  sim::NlpvModel truth = nominal;
  if (setup.vertices_from_arm && !same_arm(true_arm, setup.nominal_arm)) {
    const sim::ClosedFormArm closed_form(true_arm);
    truth.A1 = closed_form.linearize_at_rest(setup.operating_points[0]).A;
    truth.A2 = closed_form.linearize_at_rest(setup.operating_points[1]).A;
  }
  auto spectral_norm = [](const sim::StateMatrix& M) {
    return M.isZero(0.0) ? 0.0 : Eigen::JacobiSVD<sim::StateMatrix>(M).singularValues()[0];
  };
  result.uncertainty_norm =
      std::max(spectral_norm(truth.A1 - nominal.A1), spectral_norm(truth.A2 - nominal.A2)) +
      result.delta_a_norm;
  result.covered =
      setup.plant == PlantKind::Nlpv && result.uncertainty_norm <= setup.certified_L_phi;
  std::unique_ptr<sim::Plant> plant;
  auto schedule = [&scenario](double t) { return scenario.rho(t); };
  if (setup.plant == PlantKind::Nlpv) {
    plant = std::make_unique<sim::NlpvPlant>(truth, delta, schedule, scenario.dt,
                                             setup.nlpv_integrator);
  } else {
    sim::Arm& arm = workspace.arm;
    if (!same_arm(arm.parameters(), true_arm)) arm.set_parameters(true_arm);
    plant =
        std::make_unique<sim::MultibodyPlant>(arm, scenario.B, delta, scenario.dt, setup.multibody);
  }

  const sim::OutputMatrix C = output_matrix(scenario.measurement);
  const Eigen::Index p = C.rows();
  // One running estimator per entry, in order; each has its own metrics and is stepped until
  // it diverges. They are independent, so their order changes no number.
  struct Run {
    sim::Estimator* estimator;
    MetricsAccumulator metrics;
    sim::State shown;
  };
  std::vector<Run> runs;
  for (std::size_t i = 0; i < estimators.size(); ++i) {
    runs.push_back(Run{estimators[i].get(),
                       MetricsAccumulator(setup.metrics, scenario.dt, scenario.duration),
                       sim::State::Zero()});
    EstimatorOutcome outcome;
    if (ids) outcome.estimator = (*ids)[i];
    result.outcomes.push_back(outcome);
  }
  plant->reset(scenario.x0, 0.0);

  auto measure = [&](const sim::State& x) {
    sim::Output v(p);
    for (Eigen::Index i = 0; i < p; ++i)
      v[i] = scenario.measurement_noise * measurement_stream.normal();
    return std::make_pair(sim::Output(C * x + v), v);
  };

  if (exploded(scenario.x0, setup.divergence_threshold))
    throw PlantLeftEnvelope(plant_left_envelope(scenario.x0, 0.0, setup.divergence_threshold));
  const bool track_l2 = hinf && x_hat0 == scenario.x0;
  double error_energy = 0, disturbance_energy = 0;
  sim::State x = scenario.x0;
  auto [y, v] = measure(x);
  for (Run& run : runs) {
    run.estimator->reset(x_hat0, y);
    run.shown = run.estimator->estimate();
  }
  const int steps = scenario.steps();
  Sample sample{0, 0, x, {}, y};
  if (ids)
    for (std::size_t i = 0; i < runs.size(); ++i)
      sample.estimates[vocabulary::index_of((*ids)[i])] = &runs[i].shown;

  for (int k = 0;; ++k) {
    const double t = k * scenario.dt;
    const double rho =
        scenario.schedule == ScheduleKind::Measured ? measured_rho(setup, y) : scenario.rho(t);
    ++result.samples;
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (!result.outcomes[i].diverged) runs[i].metrics.add(t, x, runs[i].estimator->estimate());
    if (sink) {
      sample.t = t;
      sample.rho = rho;
      sink(sample);
    }
    if (k == steps) break;

    const sim::Input u = scenario.input(t);
    sim::State omega;
    for (int i = 0; i < sim::kStates; ++i)
      omega[i] = scenario.process_noise * process_stream.normal();
    if (track_l2) {
      error_energy += (x - hinf->estimate()).squaredNorm();
      disturbance_energy += plant->disturbance(nominal, rho, u, omega).squaredNorm() +
                            v.squaredNorm() / (setup.noise_weight * setup.noise_weight);
    }
    x = plant->step(u, omega);
    const double t_next = (k + 1) * scenario.dt;
    // The true state leaving the envelope is the plant's failure, not an estimator's: the
    // trial fails with the reason before any estimator is judged on that sample.
    if (exploded(x, setup.divergence_threshold))
      throw PlantLeftEnvelope(plant_left_envelope(x, t_next, setup.divergence_threshold));
    std::tie(y, v) = measure(x);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      EstimatorOutcome& outcome = result.outcomes[i];
      if (outcome.diverged) continue;
      Run& run = runs[i];
      run.estimator->step(rho, u, y);
      if (exploded(run.estimator->estimate(), setup.divergence_threshold)) {
        outcome.diverged = true;
        outcome.diverged_at = t_next;
      }
      run.shown = outcome.diverged ? sim::State::Constant(kNaN) : run.estimator->estimate();
    }
  }

  bool hinf_diverged = false;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EstimatorOutcome& outcome = result.outcomes[i];
    outcome.metrics = runs[i].metrics.result();
    if (outcome.diverged) outcome.metrics.invalidate();
    if (runs[i].estimator == hinf) hinf_diverged = outcome.diverged;
  }
  result.l2_gain = track_l2 && disturbance_energy > 0 && !hinf_diverged
                       ? std::sqrt(error_energy / disturbance_energy)
                       : kNaN;
  return result;
}

}  // namespace

TrialOverride sampled_override(const TrialSetup& setup, std::uint64_t seed, std::uint64_t index) {
  RandomStream payload_stream(seed, index, Stream::Payload);
  RandomStream delta_stream(seed, index, Stream::DeltaA);
  TrialOverride values;
  values.payload = sample_payload(setup.uncertainty, payload_stream);
  values.delta_a = sample_delta_a(setup.uncertainty, delta_stream).delta_A;
  return values;
}

TrialResult run_trial(const TrialSetup& setup, std::uint64_t seed, std::uint64_t index,
                      TrialWorkspace& workspace, const SampleSink& sink,
                      const TrialOverride* override) {
  std::vector<std::unique_ptr<sim::Estimator>> estimators;
  const sim::Estimator* hinf = nullptr;
  for (vocabulary::EstimatorId id : setup.estimators) {
    estimators.push_back(make_estimator(setup, id));
    if (id == vocabulary::EstimatorId::Hinf) hinf = estimators.back().get();
  }
  return simulate(setup, seed, index, workspace, estimators, &setup.estimators, hinf, sink,
                  override);
}

TrialResult run_trial_with(const TrialSetup& setup, std::uint64_t seed, std::uint64_t index,
                           TrialWorkspace& workspace,
                           const std::vector<std::unique_ptr<sim::Estimator>>& estimators) {
  return simulate(setup, seed, index, workspace, estimators, nullptr, nullptr, nullptr, nullptr);
}

}  // namespace hinfmc::study
