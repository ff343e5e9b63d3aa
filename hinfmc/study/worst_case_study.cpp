#include "hinfmc/study/worst_case_study.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/study/campaign_runner.hpp"
#include "hinfmc/vocabulary/series.hpp"

namespace hinfmc::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The box of the search: the configuration's uncertainty set, or the certified one.
void set_box(WorstCaseSettings& settings, const Config& config, const TrialSetup& setup,
             bool certified_set) {
  const auto [payload_lo, payload_hi] = payload_range(config.uncertainty);
  settings.payload_lo = payload_lo;
  settings.payload_hi = payload_hi;
  settings.delta_a_bound = config.uncertainty.delta_a_bound;
  if (!certified_set) return;
  if (setup.plant != PlantKind::Nlpv)
    throw InputError("--certified-set: the certificate covers the nlpv plant only (--plant nlpv)");
  settings.payload_lo = settings.payload_hi = config.arm.payload;
  settings.delta_a_bound = setup.certified_L_phi;
}

MonteCarloRanking compare_with_campaign(const WorstCaseRequest& request,
                                        const WorstCaseSettings& settings) {
  if (request.campaign_dir.empty()) return {};
  if (request.certified_set)
    throw InputError(
        "--campaign: not with --certified-set (the campaign's trials lie outside "
        "the certified set)");
  return rank_campaign_trials(request.campaign_dir, request.config, request.where, settings);
}

/// The noise every evaluation uses and the starts: the campaign's worst trials.
void set_noise_and_starts(WorstCaseSettings& settings, const WorstCaseRequest& request,
                          const TrialSetup& setup, const MonteCarloRanking& mc) {
  if (request.noise_trial)
    settings.noise_trial = *request.noise_trial;
  else
    settings.noise_trial = mc.worst() ? static_cast<std::uint64_t>(mc.worst()->trial) : 0;
  settings.starts.clear();
  const std::uint64_t seed = request.config.campaign.seed;
  for (std::size_t i = 0; i < mc.ranked.size() && static_cast<std::int64_t>(i) < request.starts;
       ++i)
    settings.starts.push_back(
        sampled_override(setup, seed, static_cast<std::uint64_t>(mc.ranked[i].trial)));
}

/// The trial at the worst parameters, replayed; its series (series.csv) into `csv`.
TrialResult replay_with_series(const TrialSetup& setup, std::uint64_t seed,
                               const WorstCaseSettings& settings, const TrialOverride& worst,
                               TrialWorkspace& workspace, std::ostringstream& csv) {
  const std::vector<std::string>& columns = vocabulary::series_columns();
  csv << columns[vocabulary::kSeriesTime];
  for (int j = 0; j < 4; ++j) csv << ',' << columns[vocabulary::series_truth(j)];
  for (vocabulary::EstimatorId e : setup.estimators)
    for (int j = 0; j < 4; ++j) csv << ',' << columns[vocabulary::series_estimate(e, j)];
  csv << '\n';
  return run_trial(
      setup, seed, settings.noise_trial, workspace,
      [&](const Sample& s) {
        csv << full_precision(s.t);
        for (int j = 0; j < 4; ++j) csv << ',' << full_precision(s.x[j]);
        for (vocabulary::EstimatorId e : setup.estimators)
          for (int j = 0; j < 4; ++j)
            csv << ',' << full_precision((*s.estimates[vocabulary::index_of(e)])[j]);
        csv << '\n';
      },
      &worst);
}

std::string history_csv(const std::vector<WorstCaseEvaluation>& history) {
  std::ostringstream out;
  out << "evaluation,stage,value,best\n";
  for (const WorstCaseEvaluation& h : history)
    out << h.evaluation << ',' << h.stage << ',' << full_precision(h.value) << ','
        << full_precision(h.best) << '\n';
  return out.str();
}

bool replays_monte_carlo_max(const WorstCaseResult& found, const WorstCaseSettings& settings,
                             const MonteCarloRanking& mc) {
  const RankedTrial* worst = mc.worst();
  return worst && !found.history.empty() && found.history.front().stage == "start" &&
         settings.noise_trial == static_cast<std::uint64_t>(worst->trial) &&
         found.history.front().value == worst->value;
}

Json box_json(const WorstCaseSettings& settings, bool certified_set) {
  return {{"payload", {settings.payload_lo, settings.payload_hi}},
          {"delta_a_bound", settings.delta_a_bound},
          {"initial_error", settings.initial_error},
          {"certified_set", certified_set},
          {"parametrization",
           "dA0 = s * bound * G / ||G||_2, s in [0, 1], G in [-1, 1]^(4x4) row-major; "
           "payload in its range; xhat0 = x0 + e, |e_j| <= initial_error"}};
}

Json worst_json(const WorstCaseSummary& s) {
  const WorstCaseResult& found = s.found;
  const sim::StateMatrix delta = found.worst.delta_a.value_or(sim::StateMatrix::Zero());
  return {{"value", json_number(found.value)},
          {"replayed_value", json_number(s.replayed_value)},
          {"diverged", found.diverged},
          {"found_by", found.found_by},
          {"payload", found.worst.payload.value_or(kNaN)},
          {"delta_a", to_json(Eigen::MatrixXd(delta))},
          {"delta_a_norm", s.delta_a_norm},
          {"uncertainty_norm", s.replay.uncertainty_norm},
          {"covered", s.replay.covered},
          {"x_hat0_minus_x0", found.worst.x_hat0
                                  ? Json(vector_to_json(*found.worst.x_hat0 - s.setup.scenario.x0))
                                  : Json(nullptr)},
          {"l2_gain", json_number(s.replay.l2_gain)}};
}

Json search_json(const WorstCaseSummary& s) {
  return {{"evaluations", s.found.history.size()},
          {"budget", s.settings.evaluations},
          {"global", "NLopt GN_CRS2_LM: " + s.found.global_status},
          {"local", "NLopt LN_BOBYQA: " + s.found.local_status},
          {"starts", s.settings.starts.size()},
          {"best_start", json_number(s.found.best_start)}};
}

Json monte_carlo_json(const WorstCaseSummary& s, const std::string& campaign_dir) {
  const RankedTrial* worst = s.monte_carlo.worst();
  return {
      {"max_replayed_exactly", s.replayed_monte_carlo_max},
      {"campaign", campaign_dir},
      {"trials", s.monte_carlo.trials},
      {"max", worst ? json_number(worst->value) : Json(nullptr)},
      {"max_trial", worst ? Json(worst->trial) : Json(nullptr)},
      {"search_over_max",
       !worst || !(worst->value > 0) ? Json(nullptr) : json_number(s.found.value / worst->value)}};
}

/// γ and L_φ of the H∞ design, when this search made one (it runs only the estimators the
/// objective needs).
Json certificate_json(const WorstCaseSummary& s) {
  return {{"gamma", s.has_design ? json_number(s.setup.gamma) : Json(nullptr)},
          {"L_phi", s.has_design ? Json(s.setup.certified_L_phi) : Json(nullptr)},
          {"applies", s.certificate.applies},
          {"violation", s.certificate.violation}};
}

Json worst_case_json(const WorstCaseRequest& request, const WorstCaseSummary& s) {
  const WorstCaseSettings& settings = s.settings;
  Json out;
  out["case"] = {{"plant", request.where.plant},
                 {"scenario", request.where.scenario},
                 {"measurement", request.where.measurement}};
  out["estimator"] = vocabulary::info(settings.estimator).name;
  out["versus"] = settings.versus ? Json(vocabulary::info(*settings.versus).name) : Json(nullptr);
  out["objective"] = to_string(settings.objective);
  out["state"] = settings.state == 0 ? Json("all") : Json("x" + std::to_string(settings.state));
  out["seed"] = request.config.campaign.seed;
  out["noise_trial"] = settings.noise_trial;
  out["box"] = box_json(settings, request.certified_set);
  out["worst"] = worst_json(s);
  out["search"] = search_json(s);
  out["monte_carlo"] =
      request.campaign_dir.empty() ? Json(nullptr) : monte_carlo_json(s, request.campaign_dir);
  out["certificate"] = certificate_json(s);
  out["config"] = request.config.source;
  return out;
}

}  // namespace

Config worst_case_config(const Config& config, PlantKind plant, const std::string& scenario,
                         Measurement measurement, const WorstCaseSettings& settings) {
  Config single = config;
  single.campaign.plants = {plant};
  single.campaign.scenarios = {scenario};
  single.campaign.measurements = {measurement};
  single.campaign.estimators = {settings.estimator};
  if (settings.objective == WorstCaseObjective::RmseRatio && settings.versus)
    single.campaign.estimators.push_back(*settings.versus);
  return single;
}

MonteCarloRanking rank_trials(const std::vector<vocabulary::TrialRow>& rows,
                              const vocabulary::Case& where, const WorstCaseSettings& settings) {
  // Per trial: each estimator's steady RMSE per state (+∞ when diverged), and the L2 gain.
  struct Values {
    std::map<vocabulary::EstimatorId, std::array<double, 4>> rmse;
    double l2_gain = kNaN;
  };
  std::map<std::int64_t, Values> trials;
  for (const vocabulary::TrialRow& row : rows) {
    if (row.plant != where.plant || row.scenario != where.scenario ||
        row.measurement != where.measurement || !row.estimator)
      continue;
    Values& v = trials[row.trial];
    v.l2_gain = row.l2_gain;
    v.rmse[*row.estimator][static_cast<std::size_t>(row.state - 1)] =
        row.diverged ? std::numeric_limits<double>::infinity()
                     : row.value(vocabulary::MetricId::SteadyRmse);
  }
  MonteCarloRanking mc;
  for (const auto& [trial, v] : trials) {
    // The objective of the stored trial, through the same function as the search's.
    TrialResult r;
    r.l2_gain = v.l2_gain;
    for (const auto& [id, values] : v.rmse) {
      EstimatorOutcome o;
      o.estimator = id;
      o.diverged = std::isinf(values[0]);
      o.metrics[vocabulary::MetricId::SteadyRmse] = values;
      r.outcomes.push_back(o);
    }
    const double value = worst_case_objective(r, settings);
    ++mc.trials;
    if (!std::isnan(value)) mc.ranked.push_back({trial, value});
  }
  std::stable_sort(mc.ranked.begin(), mc.ranked.end(),
                   [](const RankedTrial& a, const RankedTrial& b) { return a.value > b.value; });
  return mc;
}

MonteCarloRanking rank_campaign_trials(const std::string& dir, const Config& config,
                                       const vocabulary::Case& where,
                                       const WorstCaseSettings& settings) {
  const ResultReader results = ResultReader::open_directory(dir);
  const CampaignRecord record = results.campaign();
  // The campaign must be of this configuration; its trial count may differ (`run --trials`).
  auto without_trials = [](nlohmann::json j) {
    j["campaign"].erase("trials");
    return j;
  };
  if (without_trials(nlohmann::json::parse(record.config_json)) != without_trials(to_json(config)))
    throw InputError("--campaign " + dir +
                     ": the campaign was run with another configuration than " + config.source +
                     " (its trials would not replay); give the campaign's own file");
  if (config.sweep.active())
    throw InputError("--campaign " + dir + ": a sweep campaign; give a plain campaign");
  MonteCarloRanking mc = rank_trials(results.metric_rows(record.end_trial), where, settings);
  if (mc.trials == 0)
    throw InputError("--campaign " + dir + ": holds no trials of " + where.label());
  return mc;
}

CertificateVerdict certificate_verdict(WorstCaseObjective objective, const TrialResult& replay,
                                       double gamma) {
  CertificateVerdict verdict;
  verdict.applies = objective == WorstCaseObjective::L2Gain && replay.covered;
  verdict.violation = verdict.applies && std::isfinite(replay.l2_gain) && replay.l2_gain > gamma;
  return verdict;
}

WorstCaseSummary run_worst_case_study(const WorstCaseRequest& request) {
  WorstCaseSummary s;
  PreparedCases prepared = prepare_cases(request.case_config, CaseLabel{}.sweep_point);
  s.setup = std::move(prepared.setups.front());
  s.settings = request.settings;
  set_box(s.settings, request.config, s.setup, request.certified_set);
  s.monte_carlo = compare_with_campaign(request, s.settings);
  set_noise_and_starts(s.settings, request, s.setup, s.monte_carlo);

  const std::uint64_t seed = request.config.campaign.seed;
  TrialWorkspace workspace{sim::Arm(request.config.arm)};
  s.found = search_worst_case(s.setup, seed, s.settings, workspace);
  std::ostringstream series;
  s.replay = replay_with_series(s.setup, seed, s.settings, s.found.worst, workspace, series);
  s.series_csv = series.str();
  s.replayed_value = worst_case_objective(s.replay, s.settings);
  s.history_csv = history_csv(s.found.history);

  s.certificate = certificate_verdict(s.settings.objective, s.replay, s.setup.gamma);
  const sim::StateMatrix delta = s.found.worst.delta_a.value_or(sim::StateMatrix::Zero());
  s.delta_a_norm =
      delta.isZero(0.0) ? 0.0 : Eigen::JacobiSVD<sim::StateMatrix>(delta).singularValues()[0];
  s.replayed_monte_carlo_max = replays_monte_carlo_max(s.found, s.settings, s.monte_carlo);
  s.has_design = std::find(s.setup.estimators.begin(), s.setup.estimators.end(),
                           vocabulary::EstimatorId::Hinf) != s.setup.estimators.end();
  s.json = worst_case_json(request, s);
  return s;
}

}  // namespace hinfmc::study
