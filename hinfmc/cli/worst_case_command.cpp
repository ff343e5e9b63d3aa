// hinfmc worst-case: the uncertainty that makes one estimator do worst on one case, found
// by NLopt (study/worst_case.hpp), replayed, and compared with the Monte Carlo maximum of a
// campaign and, for the H∞ observer's L2 gain, with the certified γ.
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/config/setting_names.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/reports/document.hpp"
#include "hinfmc/reports/gnuplot.hpp"
#include "hinfmc/reports/trial_figure.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/study/campaign_runner.hpp"
#include "hinfmc/study/worst_case.hpp"
#include "hinfmc/vocabulary/series.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct WorstCaseOptions {
  std::string config_path;
  std::string out_dir;
  std::string estimator = "hinf";
  std::string versus;
  std::string objective = "steady-rmse";
  std::string state = "all";
  std::string plant, scenario, measurement;
  std::string evaluations_text = "500";
  std::string campaign_dir;
  std::string starts_text = "3";
  std::string trial_text;
  std::string initial_error_text = "0";
  bool certified_set = false;
};

vocabulary::EstimatorId estimator_option(const std::string& text, const std::string& option) {
  const auto id = vocabulary::find_estimator(text);
  if (!id)
    throw InputError(option + " '" + text + "': expected one of " + vocabulary::estimator_names());
  return *id;
}

/// The Monte Carlo side of the comparison: the campaign's trials of the case ranked by the
/// objective, recomputed from their stored metrics.
struct MonteCarlo {
  std::vector<std::pair<double, std::int64_t>> ranked;  ///< (objective, trial), worst first
  std::int64_t trials = 0;
};

MonteCarlo read_monte_carlo(const std::string& dir, const Config& config,
                            const vocabulary::Case& where, const WorstCaseSettings& settings) {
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
  // Per trial: each estimator's steady RMSE per state (+∞ when diverged), and the L2 gain.
  struct Values {
    std::map<vocabulary::EstimatorId, std::array<double, 4>> rmse;
    double l2_gain = kNaN;
  };
  std::map<std::int64_t, Values> trials;
  for (const vocabulary::TrialRow& row : results.metric_rows(record.end_trial)) {
    if (row.plant != where.plant || row.scenario != where.scenario ||
        row.measurement != where.measurement || !row.estimator)
      continue;
    Values& v = trials[row.trial];
    v.l2_gain = row.l2_gain;
    v.rmse[*row.estimator][static_cast<std::size_t>(row.state - 1)] =
        row.diverged ? std::numeric_limits<double>::infinity()
                     : row.value(vocabulary::MetricId::SteadyRmse);
  }
  MonteCarlo mc;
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
    if (!std::isnan(value)) mc.ranked.push_back({value, trial});
  }
  std::stable_sort(mc.ranked.begin(), mc.ranked.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  if (mc.trials == 0)
    throw InputError("--campaign " + dir + ": holds no trials of " + where.label());
  return mc;
}

std::string number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

void run_worst_case(const WorstCaseOptions& o) {
  const Config config = o.config_path.empty() ? default_config() : load_config(o.config_path);
  if (config.sweep.active())
    throw InputError(config.source +
                     ": a sweep campaign file; the worst-case search runs one "
                     "configuration (remove [sweep] or pick a point's values)");
  WorstCaseSettings settings;
  settings.estimator = estimator_option(o.estimator, "--estimator");
  if (!o.versus.empty()) settings.versus = estimator_option(o.versus, "--versus");
  if (o.objective == "steady-rmse")
    settings.objective = WorstCaseObjective::SteadyRmse;
  else if (o.objective == "l2-gain")
    settings.objective = WorstCaseObjective::L2Gain;
  else if (o.objective == "ratio")
    settings.objective = WorstCaseObjective::RmseRatio;
  else
    throw InputError("--objective '" + o.objective + "': expected steady-rmse, l2-gain or ratio");
  if (o.state == "all")
    settings.state = 0;
  else if (o.state.size() == 2 && o.state[0] == 'x' && o.state[1] >= '1' && o.state[1] <= '4')
    settings.state = o.state[1] - '0';
  else
    throw InputError("--state '" + o.state + "': expected x1, x2, x3, x4 or all");
  settings.evaluations = parse_integer(o.evaluations_text, "--evaluations", 20, 10000000);
  settings.initial_error = parse_real(o.initial_error_text, "--initial-error", 0.0);
  const std::int64_t starts = parse_integer(o.starts_text, "--starts", 0, 100);
  if (o.out_dir.empty()) throw InputError("--out: expected a directory path");

  // The case: the campaign's first plant, scenario and measurement unless named.
  Config single = config;
  const std::string plant_name =
      o.plant.empty() ? to_string(config.campaign.plants.front()) : o.plant;
  const std::string scenario_name =
      o.scenario.empty() ? config.campaign.scenarios.front() : o.scenario;
  const std::string measurement_name =
      o.measurement.empty() ? to_string(config.campaign_measurements().front()) : o.measurement;
  try {
    single.campaign.plants = {parse_plant(plant_name)};
  } catch (const InvalidSetting& e) {
    throw InputError(e.for_origin("--plant"));
  }
  try {
    find_scenario(scenario_name, config.scenarios);
  } catch (const InvalidSetting& e) {
    throw InputError(e.for_origin("--scenario"));
  }
  single.campaign.scenarios = {scenario_name};
  const auto measurement = kMeasurementNames.find(measurement_name);
  if (!measurement)
    throw InputError("--measurement '" + measurement_name + "': expected " +
                     kMeasurementNames.choices());
  single.campaign.measurements = {*measurement};
  // The estimators the objective needs, nothing else (each runs independently of the others).
  single.campaign.estimators = {settings.estimator};
  if (settings.objective == WorstCaseObjective::RmseRatio && settings.versus)
    single.campaign.estimators.push_back(*settings.versus);
  if (settings.objective == WorstCaseObjective::L2Gain &&
      settings.estimator != vocabulary::EstimatorId::Hinf)
    throw InputError("--objective l2-gain: expected --estimator hinf (γ bounds the H∞ observer)");
  naming_flags({"state", "evaluations", "versus", "objective", "initial_error"},
               [&] { settings.validate(); });
  single.validate();
  single.validate_for_trials();

  require_foreign_output_directory(o.out_dir, "--out");
  std::error_code error;
  fs::create_directories(fs::path(o.out_dir) / "fig", error);
  if (error || !fs::is_directory(o.out_dir))
    throw InputError("--out " + o.out_dir + ": cannot create the directory" +
                     (error ? ": " + error.message() : ""));
  const std::string dir = o.out_dir;
  for (const char* name :
       {"/worst_case.json", "/history.csv", "/series.csv", "/report.md", "/report.html"})
    require_writable_file(dir + name, "--out", {o.config_path});

  PreparedCases prepared = prepare_cases(single, CaseLabel{}.sweep_point);
  const TrialSetup& setup = prepared.setups.front();
  const vocabulary::Case where{plant_name, scenario_name, measurement_name};

  // The box: the campaign's uncertainty set, or the certified one.
  const auto [payload_lo, payload_hi] = payload_range(config.uncertainty);
  settings.payload_lo = payload_lo;
  settings.payload_hi = payload_hi;
  settings.delta_a_bound = config.uncertainty.delta_a_bound;
  if (o.certified_set) {
    if (setup.plant != PlantKind::Nlpv)
      throw InputError(
          "--certified-set: the certificate covers the nlpv plant only (--plant nlpv)");
    settings.payload_lo = settings.payload_hi = config.arm.payload;
    settings.delta_a_bound = setup.certified_L_phi;
  }

  MonteCarlo mc;
  if (!o.campaign_dir.empty()) {
    if (o.certified_set)
      throw InputError(
          "--campaign: not with --certified-set (the campaign's trials lie outside "
          "the certified set)");
    mc = read_monte_carlo(o.campaign_dir, config, where, settings);
  }
  if (!o.trial_text.empty())
    settings.noise_trial =
        static_cast<std::uint64_t>(parse_integer(o.trial_text, "--trial", 0, kMaxTrials - 1));
  else if (!mc.ranked.empty())
    settings.noise_trial = static_cast<std::uint64_t>(mc.ranked.front().second);
  for (std::size_t i = 0; i < mc.ranked.size() && static_cast<std::int64_t>(i) < starts; ++i)
    settings.starts.push_back(sampled_override(setup, config.campaign.seed,
                                               static_cast<std::uint64_t>(mc.ranked[i].second)));

  TrialWorkspace workspace{sim::Arm(config.arm)};
  const WorstCaseResult found = search_worst_case(setup, config.campaign.seed, settings, workspace);

  // The trial at the worst parameters, replayed with its series.
  std::ostringstream csv;
  const std::vector<std::string>& columns = vocabulary::series_columns();
  csv << columns[vocabulary::kSeriesTime];
  for (int j = 0; j < 4; ++j) csv << ',' << columns[vocabulary::series_truth(j)];
  for (vocabulary::EstimatorId e : setup.estimators)
    for (int j = 0; j < 4; ++j) csv << ',' << columns[vocabulary::series_estimate(e, j)];
  csv << '\n';
  const TrialResult replay = run_trial(
      setup, config.campaign.seed, settings.noise_trial, workspace,
      [&](const Sample& s) {
        csv << full_precision(s.t);
        for (int j = 0; j < 4; ++j) csv << ',' << full_precision(s.x[j]);
        for (vocabulary::EstimatorId e : setup.estimators)
          for (int j = 0; j < 4; ++j)
            csv << ',' << full_precision((*s.estimates[vocabulary::index_of(e)])[j]);
        csv << '\n';
      },
      &found.worst);
  const double replayed = worst_case_objective(replay, settings);

  std::ostringstream history;
  history << "evaluation,stage,value,best\n";
  for (const WorstCaseEvaluation& h : found.history)
    history << h.evaluation << ',' << h.stage << ',' << full_precision(h.value) << ','
            << full_precision(h.best) << '\n';

  // The certificate: γ bounds the L2 gain of the H∞ observer with x̂₀ = x₀ on covered trials.
  const bool hinf_gain = settings.objective == WorstCaseObjective::L2Gain;
  const bool violation =
      hinf_gain && replay.covered && std::isfinite(replay.l2_gain) && replay.l2_gain > setup.gamma;
  const sim::StateMatrix delta = found.worst.delta_a.value_or(sim::StateMatrix::Zero());
  const double delta_norm =
      delta.isZero(0.0) ? 0.0 : Eigen::JacobiSVD<sim::StateMatrix>(delta).singularValues()[0];

  Json out;
  out["case"] = {
      {"plant", plant_name}, {"scenario", scenario_name}, {"measurement", measurement_name}};
  out["estimator"] = vocabulary::info(settings.estimator).name;
  out["versus"] = settings.versus ? Json(vocabulary::info(*settings.versus).name) : Json(nullptr);
  out["objective"] = to_string(settings.objective);
  out["state"] = settings.state == 0 ? Json("all") : Json("x" + std::to_string(settings.state));
  out["seed"] = config.campaign.seed;
  out["noise_trial"] = settings.noise_trial;
  out["box"] = {{"payload", {settings.payload_lo, settings.payload_hi}},
                {"delta_a_bound", settings.delta_a_bound},
                {"initial_error", settings.initial_error},
                {"certified_set", o.certified_set},
                {"parametrization",
                 "dA0 = s * bound * G / ||G||_2, s in [0, 1], G in [-1, 1]^(4x4) row-major; "
                 "payload in its range; xhat0 = x0 + e, |e_j| <= initial_error"}};
  out["worst"] = {
      {"value", json_number(found.value)},
      {"replayed_value", json_number(replayed)},
      {"diverged", found.diverged},
      {"found_by", found.found_by},
      {"payload", found.worst.payload.value_or(kNaN)},
      {"delta_a", to_json(Eigen::MatrixXd(delta))},
      {"delta_a_norm", delta_norm},
      {"uncertainty_norm", replay.uncertainty_norm},
      {"covered", replay.covered},
      {"x_hat0_minus_x0", found.worst.x_hat0
                              ? Json(vector_to_json(*found.worst.x_hat0 - setup.scenario.x0))
                              : Json(nullptr)},
      {"l2_gain", json_number(replay.l2_gain)}};
  out["search"] = {{"evaluations", found.history.size()},
                   {"budget", settings.evaluations},
                   {"global", "NLopt GN_CRS2_LM: " + found.global_status},
                   {"local", "NLopt LN_BOBYQA: " + found.local_status},
                   {"starts", settings.starts.size()},
                   {"best_start", json_number(found.best_start)}};
  // The campaign's worst trial is replayed bit for bit when the search runs on its noise.
  const bool replayed_mc =
      !mc.ranked.empty() && !found.history.empty() && found.history.front().stage == "start" &&
      settings.noise_trial == static_cast<std::uint64_t>(mc.ranked.front().second) &&
      found.history.front().value == mc.ranked.front().first;
  out["monte_carlo"] = nullptr;
  if (!o.campaign_dir.empty())
    out["monte_carlo"] = {
        {"max_replayed_exactly", replayed_mc},
        {"campaign", o.campaign_dir},
        {"trials", mc.trials},
        {"max", mc.ranked.empty() ? Json(nullptr) : json_number(mc.ranked.front().first)},
        {"max_trial", mc.ranked.empty() ? Json(nullptr) : Json(mc.ranked.front().second)},
        {"search_over_max", mc.ranked.empty() || !(mc.ranked.front().first > 0)
                                ? Json(nullptr)
                                : json_number(found.value / mc.ranked.front().first)}};
  // γ and L_φ of the H∞ design, when this search made one (it runs only the estimators the
  // objective needs).
  const bool has_design = std::find(setup.estimators.begin(), setup.estimators.end(),
                                    vocabulary::EstimatorId::Hinf) != setup.estimators.end();
  out["certificate"] = {{"gamma", has_design ? json_number(setup.gamma) : Json(nullptr)},
                        {"L_phi", has_design ? Json(setup.certified_L_phi) : Json(nullptr)},
                        {"applies", hinf_gain && replay.covered},
                        {"violation", violation}};
  out["config"] = config.source;

  write_file_atomically(dir + "/worst_case.json", out.dump(2) + "\n", "--out");
  write_file_atomically(dir + "/history.csv", history.str(), "--out");
  write_file_atomically(dir + "/series.csv", csv.str(), "--out");
  const std::string title = vocabulary::info(settings.estimator).label +
                            std::string(" worst case, ") + where.label() + ", " +
                            to_string(settings.objective);
  reports::plot_trial_series(dir + "/series.csv", dir + "/fig/worst_trial", title, setup.estimators,
                             static_cast<std::size_t>(replay.samples));
  reports::plot(
      "set encoding utf8\nset grid\nset key bottom right\nset xlabel 'evaluation'\n"
      "set ylabel " +
          reports::gnuplot_string(to_string(settings.objective)) +
          "\n"
          "set datafile separator ','\nplot " +
          reports::gnuplot_path(dir + "/history.csv") +
          " using 1:3 skip 1 with points pt 7 ps 0.4 lc rgb '#999999' title "
          "'evaluation', '' using 1:4 skip 1 with lines lw 2 lc rgb '#b2182b' title "
          "'best so far'\n",
      dir + "/fig/history", 900, 500);

  // The report a reader opens.
  reports::Document doc;
  doc.heading(1, title);
  std::string verdict = "The worst " + to_string(settings.objective) + " found is " +
                        number(found.value) + (found.diverged ? " (the estimator diverged)" : "") +
                        ", after " + std::to_string(found.history.size()) +
                        " evaluations (found by the " + found.found_by + " stage).";
  if (!mc.ranked.empty())
    verdict += " The Monte Carlo maximum of the same objective over " + std::to_string(mc.trials) +
               " trials of " + o.campaign_dir + " is " + number(mc.ranked.front().first) +
               " (trial " + std::to_string(mc.ranked.front().second) + "): the search found " +
               number(found.value / mc.ranked.front().first) + " times it." +
               (replayed_mc ? " The search ran on that trial's noise and its first start "
                              "replays it bit for bit; the other starts are the next-worst "
                              "trials' payload and ΔA₀ under the same noise."
                            : " The search ran on the noise of trial " +
                                  std::to_string(settings.noise_trial) +
                                  ", so the Monte Carlo maximum is a comparison, not a start "
                                  "it replays.");
  doc.paragraph(verdict);
  if (hinf_gain) {
    if (!replay.covered)
      doc.paragraph("The worst trial lies outside the certified set (uncertainty norm " +
                    number(replay.uncertainty_norm) + " > L_φ = " + number(setup.certified_L_phi) +
                    " or the multibody plant): γ = " + number(setup.gamma) +
                    " makes no claim about it. Use --certified-set to search inside it.");
    else if (violation)
      doc.paragraph("CERTIFICATE VIOLATION: inside the certified set (uncertainty norm " +
                    number(replay.uncertainty_norm) + " <= L_φ = " + number(setup.certified_L_phi) +
                    ") the empirical L2 gain " + number(replay.l2_gain) +
                    " exceeds the certified γ = " + number(setup.gamma) +
                    "; the trial is in series.csv and the figure below.");
    else
      doc.paragraph("Inside the certified set the worst empirical L2 gain found, " +
                    number(replay.l2_gain) + ", stays below the certified γ = " +
                    number(setup.gamma) + " (ratio " + number(replay.l2_gain / setup.gamma) + ").");
  }
  doc.table({"The worst parameters (noise streams of trial " +
                 std::to_string(settings.noise_trial) + ", seed " +
                 std::to_string(config.campaign.seed) + ")",
             {"Quantity", "Value"},
             {{"payload (kg)", number(found.worst.payload.value_or(kNaN))},
              {"‖ΔA₀‖₂", number(delta_norm)},
              {"uncertainty norm", number(replay.uncertainty_norm)},
              {"covered by the certificate", replay.covered ? "yes" : "no"},
              {"objective (replayed)", number(replayed)}}});
  doc.figure({"worst_trial", "The trial at the worst parameters",
              "The true state and the estimates of the trial at the worst parameters found.", 900,
              1100});
  doc.figure({"history", "Objective per evaluation",
              "Every objective evaluation in order (starts, global CRS2 stage, local BOBYQA "
              "polish) and the best so far.",
              900, 500});
  write_file_atomically(dir + "/report.md", doc.markdown(), "--out");
  write_file_atomically(dir + "/report.html", doc.html(title), "--out");

  std::cout << verdict << "\n";
  if (hinf_gain)
    std::cout << "certified gamma " << number(setup.gamma) << ", worst L2 gain "
              << number(replay.l2_gain) << (replay.covered ? " (inside" : " (outside")
              << " the certified set)" << (violation ? ": CERTIFICATE VIOLATION" : "") << "\n";
  std::cout << "wrote " << dir << "/worst_case.json, history.csv, series.csv, report.html\n";
}

}  // namespace

void add_worst_case(CLI::App& app) {
  auto o = std::make_shared<WorstCaseOptions>();
  CLI::App* sub = app.add_subcommand(
      "worst-case",
      "Search the uncertainty set (NLopt) for the trial where an estimator does worst");
  sub->add_option("config", o->config_path, "Configuration file (TOML); default: built-in");
  sub->add_option("--out", o->out_dir, "Output directory")->required();
  sub->add_option("--estimator", o->estimator, "The estimator to hurt (default hinf)");
  sub->add_option("--objective", o->objective,
                  "steady-rmse (default), l2-gain (H∞, x̂₀ = x₀) or ratio (to --versus)");
  sub->add_option("--versus", o->versus, "The denominator of --objective ratio");
  sub->add_option("--state", o->state, "x1..x4, or all (default: √Σ over the states)");
  sub->add_option("--plant", o->plant, "The case's plant (default: the campaign's first)");
  sub->add_option("--scenario", o->scenario, "The case's scenario (default: the first)");
  sub->add_option("--measurement", o->measurement, "full or angles (default: the first)");
  sub->add_option("--evaluations", o->evaluations_text, "Objective evaluations (default 500)");
  sub->add_option("--campaign", o->campaign_dir,
                  "A campaign of this configuration: its worst trials are starting points and "
                  "its maximum the comparison");
  sub->add_option("--starts", o->starts_text, "How many of its worst trials start (default 3)");
  sub->add_option("--trial", o->trial_text,
                  "The trial index whose noise every evaluation uses (default: the campaign's "
                  "worst trial, else 0)");
  sub->add_option("--initial-error", o->initial_error_text,
                  "Also search x̂₀ = x₀ + e, |e_j| <= this (default 0: the scenario's x̂₀)");
  sub->add_flag("--certified-set", o->certified_set,
                "Search inside the certified set: nominal payload, ‖ΔA₀‖₂ <= the design's L_φ");
  sub->callback([o] { run_worst_case(*o); });
}

}  // namespace hinfmc::cli
