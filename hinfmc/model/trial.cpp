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

EstimatorCase TrialSetup::estimator_case() const {
  EstimatorCase c;
  c.model = nominal_model();
  c.C = output_matrix(scenario.measurement);
  c.dt = scenario.dt;
  c.L1 = L1;
  c.L2 = L2;
  // A payload hypothesis moves the vertices as a trial's payload moves the true ones (the
  // closed-form linearization of the arm at rest); the nominal payload keeps the nominal
  // vertices bit for bit, and user-given vertices do not move.
  c.model_at_payload = [nominal = c.model, arm = nominal_arm, points = operating_points,
                        from_arm = vertices_from_arm](double payload) {
    sim::NlpvModel model = nominal;
    if (!from_arm || payload == arm.payload) return model;
    sim::ArmParameters moved = arm;
    moved.payload = payload;
    const sim::ClosedFormArm closed_form(moved);
    model.A1 = closed_form.linearize_at_rest(points[0]).A;
    model.A2 = closed_form.linearize_at_rest(points[1]).A;
    return model;
  };
  c.payload_lo = tuning_payload_lo;
  c.payload_hi = tuning_payload_hi;
  return c;
}

std::unique_ptr<sim::BatchEstimator> make_estimator(const TrialSetup& setup,
                                                    vocabulary::EstimatorId id) {
  return setup.plans.at(id).make_batch(setup.estimator_case());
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

/// What simulate() runs: the trials of one batch, the estimators on them and who watches
/// the samples. It is read-only; the TrialWorkspace beside it is the one thread's mutable
/// resource (the thread-safety contract of model/trial.hpp).
struct SimulationRequest {
  SimulationRequest(const TrialSetup& trial_setup, std::uint64_t trial_seed)
      : setup(trial_setup), seed(trial_seed) {}
  const TrialSetup& setup;  ///< the case: plant, scenario, uncertainty, metric settings
  std::uint64_t seed;       ///< the campaign's seed; with an index it names a trial's streams
  /// The trials, one to a lane: 1..kLanes of them (a multibody plant takes one). Lanes past
  /// the last index repeat it (their results are dropped).
  std::vector<std::uint64_t> indices;
  /// Per index, the values replacing its sampled ones (nullptr: none); empty: none for all.
  std::vector<const TrialOverride*> overrides;
  /// The kernels stepped on every lane (not owned); outcome i of a trial is estimators[i]'s.
  std::vector<sim::BatchEstimator*> estimators;
  /// Names estimators[i] for the outcomes and the sample sink; nullptr: unnamed (the
  /// outcomes' `estimator` field is meaningless and a sink sees no estimate).
  const std::vector<vocabulary::EstimatorId>* ids = nullptr;
  /// The one of `estimators` whose empirical L2 gain is tracked; nullptr: l2_gain is NaN.
  const sim::BatchEstimator* hinf = nullptr;
  /// Receives lane 0's samples k = 0..N in order; nullptr: no sink.
  const SampleSink* sink = nullptr;
  /// The plant's states to record or replay (run_trials_with); nullptr: the plant steps.
  PlantRecording* recording = nullptr;
};

/// The request's trial count, 1..kLanes (one for a multibody plant); anything else is a
/// caller's bug.
int checked_trial_count(const SimulationRequest& request) {
  const int count = static_cast<int>(request.indices.size());
  if (count < 1 || count > kLanes || (request.setup.plant == PlantKind::Multibody && count != 1))
    throw std::logic_error("simulate: 1..kLaneWidth nlpv trials, or one multibody trial");
  if (!request.overrides.empty() && request.overrides.size() != request.indices.size())
    throw std::logic_error("simulate: one override (or nullptr) per trial index, or none");
  return count;
}

/// What every lane of a batch samples before it runs; a padding lane copies the last trial.
struct BatchDraws {
  std::array<std::uint64_t, kLanes> index;  ///< each lane's trial index (its streams')
  std::array<LaneDraws, kLanes> lanes;      ///< each lane's arm, vertices, ΔA and prior
  std::array<TrialResult, kLanes> results;  ///< the sampled values filled in, no outcome yet
};

BatchDraws draw_batch(const SimulationRequest& request, int count) {
  BatchDraws batch;
  for (int l = 0; l < kLanes; ++l) {
    const auto lane = static_cast<std::size_t>(l);
    if (l >= count) {  // a padding lane repeats the last trial: copy its draws
      batch.index[lane] = batch.index[lane - 1];
      batch.lanes[lane] = batch.lanes[lane - 1];
      batch.results[lane] = batch.results[lane - 1];
      continue;
    }
    const TrialOverride* override = request.overrides.empty() ? nullptr : request.overrides[lane];
    batch.index[lane] = request.indices[lane];
    batch.lanes[lane] = draw_lane(request.setup, request.seed, request.indices[lane], override,
                                  batch.results[lane]);
  }
  return batch;
}

/// The state of one batch's trial loop: the lanes' true state and measurements, the
/// estimators' divergence and running metrics, the plant failures and the L2 energies.
/// simulate() drives it one sample at a time. Each lane's numbers depend only on its own
/// trial (sim/batch.hpp).
class TrialLoop {
 public:
  /// Draws every lane, builds the plant and the accumulators, and resets the plant to x₀.
  TrialLoop(const SimulationRequest& request, TrialWorkspace& workspace)
      : request_(request),
        setup_(request.setup),
        scenario_(request.setup.scenario),
        estimators_(request.estimators),
        count_(checked_trial_count(request)),
        estimator_count_(request.estimators.size()),
        drawn_(draw_batch(request, count_)),
        process_noise_(request.seed, drawn_.index, Stream::ProcessNoise,
                       request.setup.noise.process, request.setup.noise),
        measurement_noise_(request.seed, drawn_.index, Stream::MeasurementNoise,
                           request.setup.noise.measurement, request.setup.noise),
        plant_(setup_, drawn_.lanes, workspace),
        nominal_(setup_.nominal_model()),
        C_(output_matrix(scenario_.measurement)),
        p_(C_.rows()),
        diverged_(kLanes * estimator_count_, 0),
        shown_(kLanes * estimator_count_, sim::State::Zero()),
        live_(count_),
        sample_x_(scenario_.x0),
        sample_{0, 0, sample_x_, {}, sample_y_} {
    // One metrics accumulator per (lane, estimator); each estimator is measured until it
    // diverges (the true state's statistics, shared by a lane's estimators, once per lane).
    // The estimators are independent, so their order changes no number.
    // The convergence band is the case's, per state, the same for every estimator.
    const sim::State bands = convergence_bands(setup_.metrics, C_, scenario_.measurement_noise);
    for (int l = 0; l < kLanes; ++l) {
      auto& outcomes = drawn_.results[static_cast<std::size_t>(l)].outcomes;
      for (std::size_t i = 0; i < estimator_count_; ++i) {
        metrics_.emplace_back(setup_.metrics, scenario_.dt, scenario_.duration, bands);
        EstimatorOutcome outcome;
        if (request_.ids) outcome.estimator = (*request_.ids)[i];
        outcomes.push_back(outcome);
      }
    }
    plant_.reset(scenario_.x0);
  }
  TrialLoop(const TrialLoop&) = delete;
  TrialLoop& operator=(const TrialLoop&) = delete;

  /// x₀ itself lies outside |x_j| <= divergence_threshold: no trial of the batch runs.
  bool starts_outside_envelope() const {
    return exploded(scenario_.x0, setup_.divergence_threshold);
  }
  /// Every trial of the batch, failed for its x₀.
  std::vector<BatchTrial> failed_at_start() const {
    std::vector<BatchTrial> trials(static_cast<std::size_t>(count_));
    for (BatchTrial& trial : trials)
      trial.plant_failure = plant_left_envelope(scenario_.x0, 0.0, setup_.divergence_threshold);
    return trials;
  }

  /// Sample 0: x₀ and x̂₀ on every lane, y₀ measured, the estimators reset on it.
  void start();
  /// ρ_k of every lane at t = kΔt: the scenario's schedule, or from the measured angles.
  sim::Lanes schedule(double t) const;
  /// ρ over [t, t + Δt] for the estimators' predictions: ρ(t), ρ(t + Δt/2), ρ(t + Δt) of a
  /// schedule that is a function of time (the nlpv plant's stage values); a measured ρ is
  /// held over the interval (its next value needs the next measurement).
  sim::LaneSchedule interval_schedule(double t, const sim::Lanes& rho) const;
  /// Measures sample k (t, ρ_k) of every live lane and hands lane 0's to the sink.
  void record_sample(double t, const sim::Lanes& rho);
  /// ω_k = σ_ω ξ (ξ of the process noise class) on every lane.
  sim::BatchState draw_process_noise();
  /// Adds step k to the tracked lanes' ‖e‖² and ‖w̃‖² + ‖v/w‖² sums (none tracked: nothing).
  void accumulate_l2_energy(const sim::Lanes& rho, const sim::Input& u,
                            const sim::BatchState& omega);
  /// x_{k+1} = plant.step(u_k, ω_k); fails every lane whose true state left the envelope at
  /// t_next. False when no lane of a real trial is left.
  bool step_plant(const sim::Input& u, const sim::BatchState& omega, double t_next);
  /// y_{k+1} measured and every estimator stepped to x̂_{k+1}; an estimate that explodes
  /// marks its estimator diverged at t_next.
  void step_estimators(const sim::LaneSchedule& rho, const sim::Input& u, double t_next);
  /// Each trial's result: its outcomes' metrics and its L2 gain, or its plant failure.
  std::vector<BatchTrial> finish();

 private:
  std::size_t at(int lane, std::size_t i) const {
    return static_cast<std::size_t>(lane) * estimator_count_ + i;
  }
  /// v = σ_v ξ (ξ of the measurement noise class) and y = C x + v on every lane.
  void measure();
  sim::Output lane_output(const sim::BatchOutput& batch, int lane) const {
    sim::Output out(p_);
    for (Eigen::Index i = 0; i < p_; ++i) out[i] = batch[static_cast<std::size_t>(i)][lane];
    return out;
  }

  const SimulationRequest& request_;
  const TrialSetup& setup_;
  const Scenario& scenario_;
  const std::vector<sim::BatchEstimator*>& estimators_;
  const int count_;  ///< lanes of real trials
  const std::size_t estimator_count_;
  BatchDraws drawn_;  ///< its results receive the outcomes
  NoiseLanes process_noise_;
  NoiseLanes measurement_noise_;
  BatchPlant plant_;
  const sim::NlpvModel nominal_;
  const sim::OutputMatrix C_;
  const Eigen::Index p_;
  std::vector<MetricsAccumulator> metrics_;     ///< at(lane, estimator)
  std::array<TruthAccumulator, kLanes> truth_;  ///< the true state's statistics, per lane
  std::vector<std::uint8_t> diverged_;          ///< at(lane, estimator)
  std::vector<sim::State> shown_;               ///< at(lane, estimator): NaN once diverged
  std::array<std::string, kLanes> failure_;     ///< a lane's plant failure, or empty
  int live_;                                    ///< lanes of real trials not failed
  std::array<bool, kLanes> track_l2_{};         ///< H∞ runs and x̂₀ = x₀ on the lane
  bool any_track_l2_ = false;
  std::array<double, kLanes> error_energy_{}, disturbance_energy_{};
  sim::BatchState x_{};
  sim::BatchOutput y_{}, v_{};
  std::size_t plant_steps_ = 0;  ///< steps of the plant taken (or replayed)
  sim::State sample_x_;          ///< lane 0's x and y, as the sink's sample refers to them
  sim::Output sample_y_;
  Sample sample_;
};

void TrialLoop::measure() {
  for (Eigen::Index i = 0; i < p_; ++i) {
    const sim::Lanes z = measurement_noise_.next();
    auto& vi = v_[static_cast<std::size_t>(i)];
    for (int l = 0; l < kLanes; ++l) vi[l] = scenario_.measurement_noise * z[l];
  }
  for (int l = 0; l < kLanes; ++l) {
    const sim::State x_l = sim::lane_state(x_, l);
    for (Eigen::Index i = 0; i < p_; ++i)
      y_[static_cast<std::size_t>(i)][l] = C_.row(i).dot(x_l) + v_[static_cast<std::size_t>(i)][l];
  }
}

void TrialLoop::start() {
  for (int l = 0; l < kLanes; ++l) {
    const auto lane = static_cast<std::size_t>(l);
    track_l2_[lane] = request_.hinf && drawn_.lanes[lane].x_hat0 == scenario_.x0;
    any_track_l2_ = any_track_l2_ || track_l2_[lane];
  }
  sim::BatchState x_hat0{};
  for (int l = 0; l < kLanes; ++l) {
    sim::set_lane(x_, l, scenario_.x0);
    sim::set_lane(x_hat0, l, drawn_.lanes[static_cast<std::size_t>(l)].x_hat0);
  }
  measure();
  for (std::size_t i = 0; i < estimator_count_; ++i) {
    estimators_[i]->reset(x_hat0, y_);
    for (int l = 0; l < kLanes; ++l)
      shown_[at(l, i)] = sim::lane_state(estimators_[i]->estimate(), l);
  }
  sample_y_ = lane_output(y_, 0);
  if (request_.ids)
    for (std::size_t i = 0; i < estimator_count_; ++i)
      sample_.estimates[vocabulary::index_of((*request_.ids)[i])] = &shown_[at(0, i)];
}

sim::Lanes TrialLoop::schedule(double t) const {
  sim::Lanes rho;
  if (scenario_.schedule == ScheduleKind::Measured)
    for (int l = 0; l < kLanes; ++l) rho[l] = measured_rho(setup_, lane_output(y_, l));
  else
    rho = sim::Lanes::all(scenario_.rho(t));
  return rho;
}

sim::LaneSchedule TrialLoop::interval_schedule(double t, const sim::Lanes& rho) const {
  if (scenario_.schedule == ScheduleKind::Measured) return rho;
  return {rho, sim::Lanes::all(scenario_.rho(t + scenario_.dt / 2)),
          sim::Lanes::all(scenario_.rho(t + scenario_.dt))};
}

void TrialLoop::record_sample(double t, const sim::Lanes& rho) {
  for (int l = 0; l < count_; ++l) {
    if (!failure_[static_cast<std::size_t>(l)].empty()) continue;
    ++drawn_.results[static_cast<std::size_t>(l)].samples;
    const sim::State x_l = sim::lane_state(x_, l);
    truth_[static_cast<std::size_t>(l)].add(x_l);
    for (std::size_t i = 0; i < estimator_count_; ++i)
      if (!diverged_[at(l, i)])
        metrics_[at(l, i)].add_error(t, x_l, sim::lane_state(estimators_[i]->estimate(), l));
  }
  if (request_.sink) {
    sample_.t = t;
    sample_.rho = rho[0];
    sample_x_ = sim::lane_state(x_, 0);
    sample_y_ = lane_output(y_, 0);
    (*request_.sink)(sample_);
  }
}

sim::BatchState TrialLoop::draw_process_noise() {
  sim::BatchState omega;
  for (int j = 0; j < sim::kStates; ++j) {
    const sim::Lanes z = process_noise_.next();
    for (int l = 0; l < kLanes; ++l)
      omega[static_cast<std::size_t>(j)][l] = scenario_.process_noise * z[l];
  }
  return omega;
}

void TrialLoop::accumulate_l2_energy(const sim::Lanes& rho, const sim::Input& u,
                                     const sim::BatchState& omega) {
  if (!any_track_l2_) return;  // no lane tracks it: the disturbance is not even computed
  const double weight_squared = setup_.noise_weight * setup_.noise_weight;
  const sim::BatchState w = plant_.disturbance(nominal_, rho, u, omega);
  for (int l = 0; l < kLanes; ++l) {
    const auto lane = static_cast<std::size_t>(l);
    if (!track_l2_[lane]) continue;
    error_energy_[lane] +=
        (sim::lane_state(x_, l) - sim::lane_state(request_.hinf->estimate(), l)).squaredNorm();
    disturbance_energy_[lane] +=
        sim::lane_state(w, l).squaredNorm() + lane_output(v_, l).squaredNorm() / weight_squared;
  }
}

bool TrialLoop::step_plant(const sim::Input& u, const sim::BatchState& omega, double t_next) {
  PlantRecording* recording = request_.recording;
  if (recording && recording->complete) {
    x_ = recording->states.at(plant_steps_);
  } else {
    x_ = plant_.step(u, omega);
    if (recording) recording->states.push_back(x_);
  }
  ++plant_steps_;
  // The true state leaving the envelope is the plant's failure, not an estimator's: the
  // lane's trial fails with the reason before any estimator is judged on that sample.
  for (int l = 0; l < count_; ++l) {
    auto& reason = failure_[static_cast<std::size_t>(l)];
    if (!reason.empty()) continue;
    const sim::State x_l = sim::lane_state(x_, l);
    if (exploded(x_l, setup_.divergence_threshold)) {
      reason = plant_left_envelope(x_l, t_next, setup_.divergence_threshold);
      --live_;
    }
  }
  return live_ > 0;
}

void TrialLoop::step_estimators(const sim::LaneSchedule& rho, const sim::Input& u, double t_next) {
  measure();
  for (std::size_t i = 0; i < estimator_count_; ++i) {
    // Every lane is stepped (a diverged lane's numbers stay in its lane, unused); the
    // lanes past `count_` repeat a trial and are never judged.
    estimators_[i]->step(rho, u, y_);
    for (int l = 0; l < count_; ++l) {
      std::uint8_t& gone = diverged_[at(l, i)];
      const sim::State estimate = sim::lane_state(estimators_[i]->estimate(), l);
      if (!gone && exploded(estimate, setup_.divergence_threshold)) {
        gone = 1;
        EstimatorOutcome& outcome = drawn_.results[static_cast<std::size_t>(l)].outcomes[i];
        outcome.diverged = true;
        outcome.diverged_at = t_next;
      }
      shown_[at(l, i)] = gone ? sim::State::Constant(kNaN) : estimate;
    }
  }
}

std::vector<BatchTrial> TrialLoop::finish() {
  std::size_t hinf_slot = estimator_count_;
  for (std::size_t i = 0; i < estimator_count_; ++i)
    if (estimators_[i] == request_.hinf) hinf_slot = i;
  std::vector<BatchTrial> trials(static_cast<std::size_t>(count_));
  for (int l = 0; l < count_; ++l) {
    const auto lane = static_cast<std::size_t>(l);
    BatchTrial& trial = trials[lane];
    trial.plant_failure = failure_[lane];
    if (trial.failed()) continue;
    TrialResult& result = drawn_.results[lane];
    for (std::size_t i = 0; i < estimator_count_; ++i) {
      EstimatorOutcome& outcome = result.outcomes[i];
      if (outcome.diverged)
        outcome.metrics.invalidate();
      else
        outcome.metrics = metrics_[at(l, i)].result(truth_[lane]);
    }
    const bool hinf_diverged = hinf_slot < estimator_count_ && diverged_[at(l, hinf_slot)];
    result.l2_gain = track_l2_[lane] && disturbance_energy_[lane] > 0 && !hinf_diverged
                         ? std::sqrt(error_energy_[lane] / disturbance_energy_[lane])
                         : kNaN;
    trial.result = std::move(result);
  }
  return trials;
}

/// The trial loop of run_trial(), run_trial_batch() and run_trials_with(), for any
/// estimators, on the request's 1..kLanes trials (the algorithm of model/trial.hpp).
std::vector<BatchTrial> simulate(const SimulationRequest& request, TrialWorkspace& workspace) {
  TrialLoop loop(request, workspace);
  // The plant's failure ends its lane's trial; an x₀ outside the envelope ends them all.
  if (loop.starts_outside_envelope()) return loop.failed_at_start();
  loop.start();
  const Scenario& scenario = request.setup.scenario;
  const int steps = scenario.steps();
  for (int k = 0;; ++k) {
    const double t = k * scenario.dt;
    const sim::Lanes rho = loop.schedule(t);
    loop.record_sample(t, rho);
    if (k == steps) break;
    const sim::Input u = scenario.input(t);
    const sim::BatchState omega = loop.draw_process_noise();
    loop.accumulate_l2_energy(rho, u, omega);
    const double t_next = (k + 1) * scenario.dt;
    if (!loop.step_plant(u, omega, t_next)) break;
    loop.step_estimators(loop.interval_schedule(t, rho), u, t_next);
  }
  if (request.recording) request.recording->complete = true;
  return loop.finish();
}

/// The setup's estimators, built for one batch, and the H∞ observer among them (or nullptr).
struct SetupEstimators {
  const TrialSetup& setup;
  std::vector<std::unique_ptr<sim::BatchEstimator>> owned;
  std::vector<sim::BatchEstimator*> all;
  const sim::BatchEstimator* hinf = nullptr;
  explicit SetupEstimators(const TrialSetup& trial_setup) : setup(trial_setup) {
    for (vocabulary::EstimatorId id : setup.estimators) {
      owned.push_back(make_estimator(setup, id));
      all.push_back(owned.back().get());
      if (id == vocabulary::EstimatorId::Hinf) hinf = owned.back().get();
    }
  }
  /// The trials `indices` with these estimators, named by the setup (sampled values, no
  /// sink); valid while this lives.
  SimulationRequest request_for(std::uint64_t seed, std::vector<std::uint64_t> indices) const {
    SimulationRequest request(setup, seed);
    request.indices = std::move(indices);
    request.estimators = all;
    request.ids = &setup.estimators;
    request.hinf = hinf;
    return request;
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
  SimulationRequest request = estimators.request_for(seed, {index});
  request.overrides = {override};
  if (sink) request.sink = &sink;
  return lone_result(std::move(simulate(request, workspace).front()));
}

std::vector<BatchTrial> run_trial_batch(const TrialSetup& setup, std::uint64_t seed,
                                        const std::vector<std::uint64_t>& indices,
                                        TrialWorkspace& workspace) {
  if (setup.plant == PlantKind::Multibody || indices.size() == 1) {
    std::vector<BatchTrial> trials;
    for (std::uint64_t index : indices) {
      const SetupEstimators estimators(setup);
      trials.push_back(
          std::move(simulate(estimators.request_for(seed, {index}), workspace).front()));
    }
    return trials;
  }
  std::vector<BatchTrial> trials;
  for (std::size_t first = 0; first < indices.size(); first += kLanes) {
    const std::size_t end = std::min(indices.size(), first + kLanes);
    std::vector<std::uint64_t> batch(indices.begin() + static_cast<std::ptrdiff_t>(first),
                                     indices.begin() + static_cast<std::ptrdiff_t>(end));
    const SetupEstimators estimators(setup);
    for (BatchTrial& trial : simulate(estimators.request_for(seed, std::move(batch)), workspace))
      trials.push_back(std::move(trial));
  }
  return trials;
}

std::vector<BatchTrial> run_trials_with(
    const TrialSetup& setup, std::uint64_t seed, const std::vector<std::uint64_t>& indices,
    TrialWorkspace& workspace, const std::vector<std::unique_ptr<sim::BatchEstimator>>& estimators,
    PlantRecording* recording) {
  SimulationRequest request(setup, seed);
  request.indices = indices;
  request.recording = recording;
  for (const auto& e : estimators) request.estimators.push_back(e.get());
  return simulate(request, workspace);
}

}  // namespace hinfmc::study
