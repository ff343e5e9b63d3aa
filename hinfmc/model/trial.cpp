#include "hinfmc/model/trial.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/model/random_stream.hpp"
#include "hinfmc/sim/arm_closed_form.hpp"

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

/// Some |x_j| > threshold or not finite (one pass: a NaN fails the comparison).
bool exploded(const sim::State& x, double threshold) {
  bool inside = true;
  for (int j = 0; j < sim::kStates; ++j) inside &= std::abs(x[j]) <= threshold;
  return !inside;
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

std::unique_ptr<sim::BatchEstimator> make_estimator(const TrialSetup& setup,
                                                    vocabulary::EstimatorId id) {
  const Scenario& scenario = setup.scenario;
  const sim::OutputMatrix C = output_matrix(scenario.measurement);
  switch (id) {
    case vocabulary::EstimatorId::Hinf:
      return sim::make_batch_hinf(setup.nominal_model(), C, setup.L1, setup.L2, scenario.dt);
    case vocabulary::EstimatorId::Ekf:
      if (setup.ekf_variant == EkfVariant::Paper)
        return sim::make_batch_paper_ekf(setup.nominal_model(), C, scenario.dt, setup.paper_ekf);
      return sim::make_batch_discrete_ekf(setup.nominal_model(), C, scenario.dt, setup.ekf);
    case vocabulary::EstimatorId::Ukf:
      return sim::make_batch_ukf(setup.nominal_model(), C, scenario.dt, setup.ukf);
    case vocabulary::EstimatorId::Direct:
      return sim::make_batch_direct(C, scenario.dt);
  }
  throw std::logic_error("make_estimator: an estimator without a construction");
}

namespace {

constexpr int kLanes = sim::kLaneWidth;

/// What one lane's trial samples before it runs: its arm, vertices, ΔA and prior.
struct LaneDraws {
  sim::NlpvModel truth;
  sim::ModelUncertainty delta;
  sim::ArmParameters arm;
  sim::State x_hat0;
};

LaneDraws draw_lane(const TrialSetup& setup, std::uint64_t seed, std::uint64_t index,
                    const TrialOverride* override, TrialResult& result) {
  RandomStream payload_stream(seed, index, Stream::Payload);
  RandomStream link_stream(seed, index, Stream::LinkPerturbation);
  RandomStream delta_stream(seed, index, Stream::DeltaA);
  LaneDraws draws;
  draws.x_hat0 = override && override->x_hat0 ? *override->x_hat0 : setup.scenario.x_hat0;
  draws.arm = perturb_links(setup.nominal_arm, setup.uncertainty, link_stream);
  draws.arm.payload = sample_payload(setup.uncertainty, payload_stream);
  draws.delta = sample_delta_a(setup.uncertainty, delta_stream);
  if (override) {
    if (override->payload) draws.arm.payload = *override->payload;
    if (override->delta_a) {
      // A ΔA chosen where none is sampled (bound 0) keeps the configured time variation.
      if (setup.uncertainty.delta_a_bound <= 0) {
        draws.delta.time_varying = setup.uncertainty.delta_a_time_varying;
        draws.delta.frequency = setup.uncertainty.delta_a_frequency;
      }
      draws.delta.delta_A = *override->delta_a;
    }
  }
  result.seed = seed;
  result.index = index;
  result.payload = draws.arm.payload;
  result.delta_a_norm =
      draws.delta.delta_A.isZero(0.0)
          ? 0.0
          : Eigen::JacobiSVD<sim::StateMatrix>(draws.delta.delta_A).singularValues()[0];

  const sim::NlpvModel nominal = setup.nominal_model();
  // The true vertices: the perturbed arm linearized at the operating points. The exact
  // closed-form Jacobian (checked against Simbody's linearization in tests/sim) is used for
  // speed; an unperturbed arm keeps the nominal (Simbody) vertices bit for bit. The nlpv
  // plant runs on them; for both plants they measure the model error the certificate sees.
  draws.truth = nominal;
  if (setup.vertices_from_arm && !same_arm(draws.arm, setup.nominal_arm)) {
    const sim::ClosedFormArm closed_form(draws.arm);
    draws.truth.A1 = closed_form.linearize_at_rest(setup.operating_points[0]).A;
    draws.truth.A2 = closed_form.linearize_at_rest(setup.operating_points[1]).A;
  }
  auto spectral_norm = [](const sim::StateMatrix& M) {
    return M.isZero(0.0) ? 0.0 : Eigen::JacobiSVD<sim::StateMatrix>(M).singularValues()[0];
  };
  result.uncertainty_norm = std::max(spectral_norm(draws.truth.A1 - nominal.A1),
                                     spectral_norm(draws.truth.A2 - nominal.A2)) +
                            result.delta_a_norm;
  result.covered =
      setup.plant == PlantKind::Nlpv && result.uncertainty_norm <= setup.certified_L_phi;
  return draws;
}

/// The true state of a batch: the nlpv plant on every lane, or (a batch of one trial) the
/// Simbody arm, whose state every lane then carries.
class BatchPlant {
 public:
  BatchPlant(const TrialSetup& setup, const std::array<LaneDraws, kLanes>& lanes,
             TrialWorkspace& workspace) {
    const Scenario& scenario = setup.scenario;
    if (setup.plant == PlantKind::Nlpv) {
      std::array<sim::NlpvModel, kLanes> truths;
      std::array<sim::ModelUncertainty, kLanes> deltas;
      for (std::size_t l = 0; l < lanes.size(); ++l) {
        truths[l] = lanes[l].truth;
        deltas[l] = lanes[l].delta;
      }
      nlpv_ = std::make_unique<sim::BatchNlpvPlant>(
          truths, deltas, [&scenario](double t) { return scenario.rho(t); }, scenario.dt,
          setup.nlpv_integrator);
    } else {
      sim::Arm& arm = workspace.arm;
      if (!same_arm(arm.parameters(), lanes[0].arm)) arm.set_parameters(lanes[0].arm);
      multibody_ = std::make_unique<sim::MultibodyPlant>(arm, scenario.B, lanes[0].delta,
                                                         scenario.dt, setup.multibody);
    }
  }
  void reset(const sim::State& x0) {
    if (nlpv_) {
      sim::BatchState x;
      for (int l = 0; l < kLanes; ++l) sim::set_lane(x, l, x0);
      nlpv_->reset(x, 0.0);
    } else {
      multibody_->reset(x0, 0.0);
    }
  }
  sim::BatchState step(const sim::Input& u, const sim::BatchState& omega) {
    if (nlpv_) return nlpv_->step(u, omega);
    return broadcast(multibody_->step(u, sim::lane_state(omega, 0)));
  }
  sim::BatchState disturbance(const sim::NlpvModel& nominal, const sim::Lanes& rho,
                              const sim::Input& u, const sim::BatchState& omega) {
    if (nlpv_) return nlpv_->disturbance(nominal, rho, u, omega);
    return broadcast(multibody_->disturbance(nominal, rho[0], u, sim::lane_state(omega, 0)));
  }

 private:
  static sim::BatchState broadcast(const sim::State& x) {
    sim::BatchState out;
    for (int l = 0; l < kLanes; ++l) sim::set_lane(out, l, x);
    return out;
  }
  std::unique_ptr<sim::BatchNlpvPlant> nlpv_;
  std::unique_ptr<sim::MultibodyPlant> multibody_;
};

/// The trial loop of run_trial() and run_trial_batch() for any estimators, on the trials
/// `indices` (1..kLanes; a multibody plant takes one). Lanes past the last index repeat it
/// (their results are dropped). `ids`, when given, names the estimators (for the outcomes
/// and the sample sink); `hinf` (or nullptr) is the one whose L2 gain is tracked. `sink`
/// sees lane 0. Each lane's numbers depend only on its own trial (sim/batch.hpp).
std::vector<BatchTrial> simulate(const TrialSetup& setup, std::uint64_t seed,
                                 const std::vector<std::uint64_t>& indices,
                                 const std::vector<const TrialOverride*>& overrides,
                                 TrialWorkspace& workspace,
                                 const std::vector<sim::BatchEstimator*>& estimators,
                                 const std::vector<vocabulary::EstimatorId>* ids,
                                 const sim::BatchEstimator* hinf, const SampleSink& sink) {
  const int count = static_cast<int>(indices.size());
  if (count < 1 || count > kLanes || (setup.plant == PlantKind::Multibody && count != 1))
    throw std::logic_error("simulate: 1..kLaneWidth nlpv trials, or one multibody trial");
  const Scenario& scenario = setup.scenario;
  std::vector<BatchTrial> trials(static_cast<std::size_t>(count));
  std::array<std::uint64_t, kLanes> lane_index;
  std::array<LaneDraws, kLanes> draws;
  std::array<TrialResult, kLanes> results;
  for (int l = 0; l < kLanes; ++l) {
    const auto lane = static_cast<std::size_t>(l);
    if (l >= count) {  // a padding lane repeats the last trial: copy its draws
      lane_index[lane] = lane_index[lane - 1];
      draws[lane] = draws[lane - 1];
      results[lane] = results[lane - 1];
      continue;
    }
    lane_index[lane] = indices[lane];
    draws[lane] = draw_lane(setup, seed, indices[lane], overrides[lane], results[lane]);
  }
  NormalLanes process_noise(seed, lane_index, Stream::ProcessNoise);
  NormalLanes measurement_noise(seed, lane_index, Stream::MeasurementNoise);
  BatchPlant plant(setup, draws, workspace);

  const sim::NlpvModel nominal = setup.nominal_model();
  const sim::OutputMatrix C = output_matrix(scenario.measurement);
  const Eigen::Index p = C.rows();
  const std::size_t E = estimators.size();
  // One metrics accumulator per (lane, estimator); each estimator is measured until it
  // diverges (the true state's statistics, shared by a lane's estimators, once per lane). The
  // estimators are independent, so their order changes no number.
  std::vector<MetricsAccumulator> metrics;
  std::array<TruthAccumulator, kLanes> truth;  // the true state's statistics, per lane
  std::vector<std::uint8_t> diverged(kLanes * E, 0);
  std::vector<sim::State> shown(kLanes * E, sim::State::Zero());
  for (int l = 0; l < kLanes; ++l) {
    auto& outcomes = results[static_cast<std::size_t>(l)].outcomes;
    for (std::size_t i = 0; i < E; ++i) {
      metrics.emplace_back(setup.metrics, scenario.dt, scenario.duration);
      EstimatorOutcome outcome;
      if (ids) outcome.estimator = (*ids)[i];
      outcomes.push_back(outcome);
    }
  }
  auto at = [E](int lane, std::size_t i) { return static_cast<std::size_t>(lane) * E + i; };
  plant.reset(scenario.x0);

  sim::BatchOutput y{}, v{};
  auto measure = [&](const sim::BatchState& x) {
    for (Eigen::Index i = 0; i < p; ++i) {
      const sim::Lanes z = measurement_noise.next();
      auto& vi = v[static_cast<std::size_t>(i)];
      for (int l = 0; l < kLanes; ++l) vi[l] = scenario.measurement_noise * z[l];
    }
    for (int l = 0; l < kLanes; ++l) {
      const sim::State x_l = sim::lane_state(x, l);
      for (Eigen::Index i = 0; i < p; ++i)
        y[static_cast<std::size_t>(i)][l] = C.row(i).dot(x_l) + v[static_cast<std::size_t>(i)][l];
    }
  };
  auto lane_output = [p](const sim::BatchOutput& batch, int lane) {
    sim::Output out(p);
    for (Eigen::Index i = 0; i < p; ++i) out[i] = batch[static_cast<std::size_t>(i)][lane];
    return out;
  };

  // The plant's failure ends its lane's trial; `live` counts the lanes of real trials left.
  std::array<std::string, kLanes> failure;
  int live = count;
  if (exploded(scenario.x0, setup.divergence_threshold)) {
    for (BatchTrial& trial : trials)
      trial.plant_failure = plant_left_envelope(scenario.x0, 0.0, setup.divergence_threshold);
    return trials;
  }
  std::array<bool, kLanes> track_l2;
  std::array<double, kLanes> error_energy{}, disturbance_energy{};
  std::size_t hinf_slot = E;
  for (std::size_t i = 0; i < E; ++i)
    if (estimators[i] == hinf) hinf_slot = i;
  bool any_track_l2 = false;
  for (int l = 0; l < kLanes; ++l) {
    const auto lane = static_cast<std::size_t>(l);
    track_l2[lane] = hinf && draws[lane].x_hat0 == scenario.x0;
    any_track_l2 = any_track_l2 || track_l2[lane];
  }

  sim::BatchState x{}, x_hat0{};
  for (int l = 0; l < kLanes; ++l) {
    sim::set_lane(x, l, scenario.x0);
    sim::set_lane(x_hat0, l, draws[static_cast<std::size_t>(l)].x_hat0);
  }
  measure(x);
  for (std::size_t i = 0; i < E; ++i) {
    estimators[i]->reset(x_hat0, y);
    for (int l = 0; l < kLanes; ++l)
      shown[at(l, i)] = sim::lane_state(estimators[i]->estimate(), l);
  }
  const int steps = scenario.steps();
  sim::State sample_x = scenario.x0;
  sim::Output sample_y = lane_output(y, 0);
  Sample sample{0, 0, sample_x, {}, sample_y};
  if (ids)
    for (std::size_t i = 0; i < E; ++i)
      sample.estimates[vocabulary::index_of((*ids)[i])] = &shown[at(0, i)];

  const double weight_squared = setup.noise_weight * setup.noise_weight;
  for (int k = 0;; ++k) {
    const double t = k * scenario.dt;
    sim::Lanes rho;
    if (scenario.schedule == ScheduleKind::Measured)
      for (int l = 0; l < kLanes; ++l) rho[l] = measured_rho(setup, lane_output(y, l));
    else
      rho = sim::Lanes::all(scenario.rho(t));
    for (int l = 0; l < count; ++l) {
      if (!failure[static_cast<std::size_t>(l)].empty()) continue;
      ++results[static_cast<std::size_t>(l)].samples;
      const sim::State x_l = sim::lane_state(x, l);
      truth[static_cast<std::size_t>(l)].add(x_l);
      for (std::size_t i = 0; i < E; ++i)
        if (!diverged[at(l, i)])
          metrics[at(l, i)].add_error(t, x_l, sim::lane_state(estimators[i]->estimate(), l));
    }
    if (sink) {
      sample.t = t;
      sample.rho = rho[0];
      sample_x = sim::lane_state(x, 0);
      sample_y = lane_output(y, 0);
      sink(sample);
    }
    if (k == steps) break;

    const sim::Input u = scenario.input(t);
    sim::BatchState omega;
    for (int j = 0; j < sim::kStates; ++j) {
      const sim::Lanes z = process_noise.next();
      for (int l = 0; l < kLanes; ++l)
        omega[static_cast<std::size_t>(j)][l] = scenario.process_noise * z[l];
    }
    if (any_track_l2) {
      const sim::BatchState w = plant.disturbance(nominal, rho, u, omega);
      for (int l = 0; l < kLanes; ++l) {
        const auto lane = static_cast<std::size_t>(l);
        if (!track_l2[lane]) continue;
        error_energy[lane] +=
            (sim::lane_state(x, l) - sim::lane_state(hinf->estimate(), l)).squaredNorm();
        disturbance_energy[lane] +=
            sim::lane_state(w, l).squaredNorm() + lane_output(v, l).squaredNorm() / weight_squared;
      }
    }
    x = plant.step(u, omega);
    const double t_next = (k + 1) * scenario.dt;
    // The true state leaving the envelope is the plant's failure, not an estimator's: the
    // lane's trial fails with the reason before any estimator is judged on that sample.
    for (int l = 0; l < count; ++l) {
      auto& reason = failure[static_cast<std::size_t>(l)];
      if (!reason.empty()) continue;
      const sim::State x_l = sim::lane_state(x, l);
      if (exploded(x_l, setup.divergence_threshold)) {
        reason = plant_left_envelope(x_l, t_next, setup.divergence_threshold);
        --live;
      }
    }
    if (live == 0) break;
    measure(x);
    for (std::size_t i = 0; i < E; ++i) {
      // Every lane is stepped (a diverged lane's numbers stay in its lane, unused); the
      // lanes past `count` repeat a trial and are never judged.
      estimators[i]->step(rho, u, y);
      for (int l = 0; l < count; ++l) {
        std::uint8_t& gone = diverged[at(l, i)];
        const sim::State estimate = sim::lane_state(estimators[i]->estimate(), l);
        if (!gone && exploded(estimate, setup.divergence_threshold)) {
          gone = 1;
          results[static_cast<std::size_t>(l)].outcomes[i].diverged = true;
          results[static_cast<std::size_t>(l)].outcomes[i].diverged_at = t_next;
        }
        shown[at(l, i)] = gone ? sim::State::Constant(kNaN) : estimate;
      }
    }
  }

  for (int l = 0; l < count; ++l) {
    const auto lane = static_cast<std::size_t>(l);
    BatchTrial& trial = trials[lane];
    trial.plant_failure = failure[lane];
    if (trial.failed()) continue;
    TrialResult& result = results[lane];
    for (std::size_t i = 0; i < E; ++i) {
      EstimatorOutcome& outcome = result.outcomes[i];
      if (outcome.diverged)
        outcome.metrics.invalidate();
      else
        outcome.metrics = metrics[at(l, i)].result(truth[lane]);
    }
    const bool hinf_diverged = hinf_slot < E && diverged[at(l, hinf_slot)];
    result.l2_gain = track_l2[lane] && disturbance_energy[lane] > 0 && !hinf_diverged
                         ? std::sqrt(error_energy[lane] / disturbance_energy[lane])
                         : kNaN;
    trial.result = std::move(result);
  }
  return trials;
}

/// The setup's estimators, built for one batch, and the H∞ observer among them (or nullptr).
struct SetupEstimators {
  std::vector<std::unique_ptr<sim::BatchEstimator>> owned;
  std::vector<sim::BatchEstimator*> all;
  const sim::BatchEstimator* hinf = nullptr;
  explicit SetupEstimators(const TrialSetup& setup) {
    for (vocabulary::EstimatorId id : setup.estimators) {
      owned.push_back(make_estimator(setup, id));
      all.push_back(owned.back().get());
      if (id == vocabulary::EstimatorId::Hinf) hinf = owned.back().get();
    }
  }
};

TrialResult lone_result(BatchTrial trial) {
  if (trial.failed()) throw PlantLeftEnvelope(trial.plant_failure);
  return std::move(trial.result);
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
  const SetupEstimators estimators(setup);
  return lone_result(std::move(simulate(setup, seed, {index}, {override}, workspace, estimators.all,
                                        &setup.estimators, estimators.hinf, sink)
                                   .front()));
}

std::vector<BatchTrial> run_trial_batch(const TrialSetup& setup, std::uint64_t seed,
                                        const std::vector<std::uint64_t>& indices,
                                        TrialWorkspace& workspace) {
  if (setup.plant == PlantKind::Multibody || indices.size() == 1) {
    std::vector<BatchTrial> trials;
    for (std::uint64_t index : indices) {
      const SetupEstimators estimators(setup);
      trials.push_back(
          std::move(simulate(setup, seed, {index}, {nullptr}, workspace, estimators.all,
                             &setup.estimators, estimators.hinf, nullptr)
                        .front()));
    }
    return trials;
  }
  std::vector<BatchTrial> trials;
  for (std::size_t first = 0; first < indices.size(); first += kLanes) {
    const std::size_t end = std::min(indices.size(), first + kLanes);
    const std::vector<std::uint64_t> batch(indices.begin() + static_cast<std::ptrdiff_t>(first),
                                           indices.begin() + static_cast<std::ptrdiff_t>(end));
    const SetupEstimators estimators(setup);
    for (BatchTrial& trial :
         simulate(setup, seed, batch, std::vector<const TrialOverride*>(batch.size(), nullptr),
                  workspace, estimators.all, &setup.estimators, estimators.hinf, nullptr))
      trials.push_back(std::move(trial));
  }
  return trials;
}

std::vector<BatchTrial> run_trials_with(
    const TrialSetup& setup, std::uint64_t seed, const std::vector<std::uint64_t>& indices,
    TrialWorkspace& workspace,
    const std::vector<std::unique_ptr<sim::BatchEstimator>>& estimators) {
  std::vector<sim::BatchEstimator*> all;
  for (const auto& e : estimators) all.push_back(e.get());
  return simulate(setup, seed, indices, std::vector<const TrialOverride*>(indices.size(), nullptr),
                  workspace, all, nullptr, nullptr, nullptr);
}

}  // namespace hinfmc::study
