#include "hinfmc/study/reproduction_study.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/config/setting_names.hpp"
#include "hinfmc/engine/mpi_context.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/trial.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/store/summarize.hpp"
#include "hinfmc/study/campaign_runner.hpp"
#include "hinfmc/synthesis/json.hpp"

namespace hinfmc::study {

namespace {

namespace fs = std::filesystem;
using OrderedJson = vocabulary::OrderedJson;

Config base_config(std::int64_t trials, std::uint64_t seed) {
  Config config = default_config();
  config.campaign.trials = trials;
  config.campaign.seed = seed;
  config.campaign.plants = {PlantKind::Nlpv};
  config.campaign.scenarios = {"paper-1", "paper-2"};
  config.uncertainty.payload = UncertaintyModel::Payload::Fixed;
  config.uncertainty.payload_mean = config.arm.payload;
  config.uncertainty.delta_a_bound = 0.09;
  config.synthesis.measurement = Measurement::Full;
  config.synthesis.L_phi = 0.09;
  // The paper's two estimators and the trivial baseline x̂ = y that beats them with C = I.
  config.campaign.estimators = {vocabulary::EstimatorId::Hinf, vocabulary::EstimatorId::Ekf,
                                vocabulary::EstimatorId::Direct};
  return config;
}

}  // namespace

Config paper_faithful_config(std::int64_t trials, std::uint64_t seed) {
  Config config = base_config(trials, seed);
  config.campaign.name = "reproduce-paper-faithful";
  config.synthesis.formulation = synthesis::Formulation::Paper;
  config.synthesis.L_f = 1.289;
  config.synthesis.P_at_least_identity = true;
  config.synthesis.disk = true;
  config.settings<EkfSettings>().variant = EkfVariant::Paper;
  config.settings<EkfSettings>().filter.noise = NoiseModel::Paper;
  config.nlpv_integrator = sim::PlantIntegrator::Euler;
  return config;
}

Config rigorous_config(std::int64_t trials, std::uint64_t seed) {
  Config config = base_config(trials, seed);
  config.campaign.name = "reproduce-rigorous";
  config.synthesis.formulation = synthesis::Formulation::BoundedReal;
  config.synthesis.L_f = 0.5;
  config.synthesis.disk = true;
  config.settings<EkfSettings>().variant = EkfVariant::Discrete;
  config.settings<EkfSettings>().filter.noise = NoiseModel::Tuned;
  // One q_d I by the unweighted sum: the paper's Q is q I, and its tables weigh the states
  // alike (the reproduction report gives the chosen q_d).
  config.settings<EkfSettings>().filter.q_shape = QShape::Scalar;
  config.calibration.criterion = CalibrationCriterion::Sum;
  // The reproduction's EKF predicts by Euler, as the paper's does.
  config.settings<EkfSettings>().filter.prediction = PredictionChoice::Euler;
  config.nlpv_integrator = sim::PlantIntegrator::RungeKutta4;
  return config;
}

namespace {

/// Runs one campaign into dir and gathers what the reproduction needs from its database.
vocabulary::ReproducedSettings run_settings(const Config& config, const std::string& label,
                                            const std::string& description, const fs::path& dir,
                                            const ReproductionOptions& reproduction) {
  RunOptions options;
  options.out_dir = dir.string();
  options.threads = reproduction.threads;
  options.resume = reproduction.resume && fs::exists(dir / "results.sqlite");
  const CampaignRunSummary run = run_campaign(config, options);
  // Under mpirun every rank runs the campaign; rank 0 alone reads and reports it.
  const bool root = MpiContext::instance().rank() == 0;
  if (run.outcome == RunOutcome::Interrupted) {
    if (!root) throw Interrupted("");
    write_summary(dir.string(), ResultReader::Integrity::WrittenHere);
    throw Interrupted("interrupted; " + std::to_string(run.trials_committed) + " of " +
                      std::to_string(config.campaign.trials) + " trials of the " + label +
                      " campaign are committed in " + dir.string() +
                      "; no report was written; continue with: hinfmc reproduce --out " +
                      shell_word(reproduction.out_dir) + " --trials " +
                      std::to_string(reproduction.trials) + " --seed " +
                      std::to_string(reproduction.seed) + " --resume");
  }
  vocabulary::ReproducedSettings settings;
  settings.label = label;
  settings.description = description;
  settings.campaign_dir = dir.filename().string();
  if (!root) return settings;
  settings.summary = write_summary(dir.string(), ResultReader::Integrity::WrittenHere);
  const ResultReader results =
      ResultReader::open_directory(dir.string(), ResultReader::Integrity::WrittenHere);
  const OrderedJson stored = OrderedJson::parse(results.campaign().design_json);
  settings.design = stored.at(0);
  settings.calibration = OrderedJson::array();
  for (const auto& entry : stored)
    if (entry.contains("calibration")) settings.calibration.push_back(entry["calibration"]);
  settings.seeded_run = results.trial_metric_rows(0);
  return settings;
}

/// How often the true state leaves the paper EKF's clip box [−clip, clip], per state, in
/// trial 0 of each scenario of the paper-faithful settings.
OrderedJson clip_evidence(Config faithful) {
  // Only the true trajectory matters here: the cheapest estimator, no LMI.
  faithful.campaign.estimators = {vocabulary::EstimatorId::Direct};
  OrderedJson evidence = OrderedJson::object();
  for (const std::string& name : faithful.campaign.scenarios) {
    Scenario scenario = find_scenario(name, faithful.scenarios);
    const TrialSetup setup =
        make_trial_setup(faithful, scenario, PlantKind::Nlpv, vertices_only(faithful));
    TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
    std::array<std::int64_t, 4> outside{};
    std::int64_t samples = 0;
    std::array<double, 4> largest{};
    run_trial(setup, faithful.campaign.seed, 0, workspace, [&](const Sample& s) {
      ++samples;
      for (int j = 0; j < 4; ++j) {
        outside[j] += std::abs(s.x[j]) > faithful.settings<EkfSettings>().clip;
        largest[j] = std::max(largest[j], std::abs(s.x[j]));
      }
    });
    OrderedJson share = OrderedJson::array(), peak = OrderedJson::array();
    for (int j = 0; j < 4; ++j) {
      share.push_back(double(outside[j]) / double(samples));
      peak.push_back(largest[j]);
    }
    evidence[name] = {{"share_outside", share}, {"max_abs", peak}};
  }
  return {{"clip", faithful.settings<EkfSettings>().clip}, {"scenarios", evidence}};
}

/// The paper's Euler covariance step against the discrete one, on the problem where it
/// matters: angles-only measurement, Q and R matched to the true noise, no clip to hide a
/// divergence; `trials` nlpv paper-1 trials of each.
OrderedJson covariance_evidence(const Config& rigorous, std::int64_t trials) {
  Config angles = rigorous;
  angles.synthesis.measurement = Measurement::Angles;
  angles.campaign.estimators = {vocabulary::EstimatorId::Ekf};
  angles.settings<EkfSettings>().filter.noise = NoiseModel::Matched;
  angles.settings<EkfSettings>().clip = 1e6;
  OrderedJson evidence = OrderedJson::object();
  for (EkfVariant variant : {EkfVariant::Paper, EkfVariant::Discrete}) {
    angles.settings<EkfSettings>().variant = variant;
    const TrialSetup setup =
        make_trial_setup(angles, paper_scenario(1), PlantKind::Nlpv, vertices_only(angles));
    TrialWorkspace workspace{sim::Arm(setup.nominal_arm)};
    std::int64_t diverged = 0;
    std::vector<double> times;
    for (std::int64_t i = 0; i < trials; ++i) {
      const TrialResult result =
          run_trial(setup, angles.campaign.seed, static_cast<std::uint64_t>(i), workspace);
      if (result.outcomes[0].diverged) {
        ++diverged;
        times.push_back(result.outcomes[0].diverged_at);
      }
    }
    std::sort(times.begin(), times.end());
    evidence[kEkfVariantNames.name(variant)] = {
        {"trials", trials},
        {"diverged", diverged},
        {"median_divergence_time",
         times.empty() ? OrderedJson(nullptr) : OrderedJson(times[times.size() / 2])}};
  }
  const sim::KalmanNoise matched = resolve_noise(
      angles.settings<EkfSettings>().filter,
      scenario_noise(paper_scenario(1), ProcessNoiseEntry::EveryState, sim::Prediction::Euler));
  evidence["q_d"] = matched.q_d;
  evidence["r"] = matched.r;
  return evidence;
}

OrderedJson fairness_evidence(const Config& faithful, const Config& rigorous, std::int64_t trials) {
  FilterSettings matched;
  matched.noise = NoiseModel::Matched;
  const Scenario scenario = paper_scenario(1);
  return {
      {"clip", clip_evidence(faithful)},
      {"covariance_step", covariance_evidence(rigorous, trials)},
      {"paper_q_d", resolve_noise(faithful.settings<EkfSettings>().filter,
                                  scenario_noise(scenario, ProcessNoiseEntry::EveryState,
                                                 sim::Prediction::Euler))
                        .q_d},
      {"matched_q_d", resolve_noise(matched, scenario_noise(scenario, ProcessNoiseEntry::EveryState,
                                                            sim::Prediction::Euler))
                          .q_d}};
}

double max_gain_norm(const synthesis::SynthesisResult& result) {
  double worst = 0;
  if (result.certified())
    for (const Eigen::MatrixXd& L : result.gains()) worst = std::max(worst, L.norm());
  return worst;
}

}  // namespace

void ReproductionOptions::validate() const {
  if (out_dir.empty()) throw InvalidSetting("out", "", "a directory path");
  if (trials < 2 || trials > 1000000)
    throw InvalidSetting("trials", std::to_string(trials), "an integer in [2, 1000000]");
  if (threads < 0 || threads > 1024)
    throw InvalidSetting("threads", std::to_string(threads), "0 (all cores) to 1024");
}

vocabulary::ReproductionInput run_reproduction(const ReproductionOptions& o) {
  o.validate();
  const auto start = std::chrono::steady_clock::now();
  const fs::path out(o.out_dir);
  bool any = false;
  for (const char* sub : {kFaithfulDir, kRigorousDir}) {
    const bool held = fs::exists(out / sub / "results.sqlite");
    any = any || held;
    if (held && !o.resume)
      throw InvalidSetting("out", o.out_dir,
                           "a directory without a reproduction (" + (out / sub).string() +
                               " already holds a campaign; continue it with --resume)");
  }
  if (o.resume && !any)
    throw InvalidSetting("resume", o.out_dir, "a directory holding a reproduction to continue");
  std::error_code error;
  fs::create_directories(out, error);
  if (error || !fs::is_directory(out))
    throw InvalidSetting("out", o.out_dir, "a directory that can be created");

  const std::int64_t trials = o.trials;
  const std::uint64_t seed = o.seed;
  vocabulary::ReproductionInput input;
  input.seed = seed;
  input.trials = trials;
  const Config faithful = paper_faithful_config(trials, seed);
  const Config rigorous = rigorous_config(trials, seed);
  input.faithful = run_settings(
      faithful, "paper-faithful",
      "LMI (21) as printed with L_f = 1.289, L_φ = 0.09, C = I, normalized by P ⪰ I and "
      "constrained to the Euler disk (r = 0.9/Δt); EKF exactly as printed (§3.5); Euler-stepped "
      "nlpv plant; ω, v as in §4.1; ΔA constant with ‖ΔA‖₂ ≤ 0.09; no payload change.",
      out / kFaithfulDir, o);
  input.rigorous = run_settings(
      rigorous, "rigorous",
      "Bounded-real LMI (DESIGN.md §2b) with the exact L_f = 0.5 of Φ = 0.5 sin(x), C = I, "
      "Euler disk; discrete EKF (Bu, exact Jacobian, P⁻ = ΦPΦᵀ + Q_d, Joseph update, no clip) "
      "with Q_d tuned on calibration trials; RK4 nlpv plant; same noise, ΔA and seeds.",
      out / kRigorousDir, o);

  // The evidence below is rank 0's alone (no campaign, nothing collective).
  if (MpiContext::instance().rank() != 0) return input;

  // Evidence: LMI (21) unnormalized, and γ against the gain bound κ.
  Config unnormalized = faithful;
  unnormalized.synthesis.P_at_least_identity = false;
  unnormalized.synthesis.disk = false;
  input.unnormalized_paper_lmi = OrderedJson::parse(
      synthesis::to_json(synthesis::synthesize(make_problem(unnormalized, Measurement::Full, 0.5)))
          .dump());
  input.kappa_sweep = OrderedJson::array();
  for (double kappa : {1000.0, 100.0, 10.0}) {
    Config bounded = unnormalized;
    bounded.synthesis.P_at_least_identity = true;
    bounded.synthesis.kappa = kappa;
    const synthesis::SynthesisResult result =
        synthesis::synthesize(make_problem(bounded, Measurement::Full, 0.5));
    input.kappa_sweep.push_back(
        {{"kappa", kappa},
         {"gamma", result.certified() ? OrderedJson(result.gamma) : OrderedJson()},
         {"max_gain_norm", max_gain_norm(result)},
         {"status", synthesis::to_string(result.solver.status)}});
  }
  const std::vector<sim::StateMatrix> vertices = nominal_vertices(faithful);
  input.vertices = OrderedJson::array();
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    OrderedJson A = OrderedJson::array();
    for (int r = 0; r < 4; ++r)
      A.push_back({vertices[i](r, 0), vertices[i](r, 1), vertices[i](r, 2), vertices[i](r, 3)});
    input.vertices.push_back(
        {{"q", {faithful.operating_points[i][0], faithful.operating_points[i][1]}}, {"A", A}});
  }
  input.lipschitz = OrderedJson::parse(to_json(estimate_lipschitz(faithful, 0.5)).dump());
  input.fairness = fairness_evidence(faithful, rigorous, std::min<std::int64_t>(trials, 50));
  input.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return input;
}

}  // namespace hinfmc::study
