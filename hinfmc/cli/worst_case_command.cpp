// hinfmc worst-case: the uncertainty that makes one estimator do worst on one case, found
// by NLopt, replayed, and compared with the Monte Carlo maximum of a campaign and, for the H∞
// observer's L2 gain, with the certified γ (study/worst_case_study.hpp); the report and its
// figures are reports/worst_case_report.hpp's. Here: the flags, their checks, the files, the
// console.
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/config/setting_names.hpp"
#include "hinfmc/reports/worst_case_report.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/study/worst_case_study.hpp"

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
  std::string state;  ///< empty: not given (all)
  std::string plant, scenario, measurement;
  std::string evaluations_text = "500";
  std::string campaign_dir;
  std::string starts_text;  ///< empty: not given (3)
  std::string trial_text;
  std::string initial_error_text;  ///< empty: not given (0)
  bool certified_set = false;
};

vocabulary::EstimatorId estimator_option(const std::string& text, const std::string& option) {
  const auto id = vocabulary::find_estimator(text);
  if (!id)
    throw InputError(option + " '" + text + "': expected one of " + vocabulary::estimator_names());
  return *id;
}

/// A flag that would be silently ignored by the other flags is refused, naming both.
void refuse_inapplicable_flags(const WorstCaseOptions& o) {
  if (!o.versus.empty() && o.objective != "ratio")
    throw InputError("--versus " + o.versus + " with --objective " + o.objective +
                     ": expected --objective ratio (--versus names the ratio's denominator)");
  if (!o.starts_text.empty() && o.campaign_dir.empty())
    throw InputError("--starts " + o.starts_text +
                     " without --campaign: expected --campaign DIR (the starts are its worst "
                     "trials)");
  if (!o.state.empty() && o.objective == "l2-gain")
    throw InputError("--state " + o.state +
                     " with --objective l2-gain: expected no --state (the L2 gain is over the "
                     "whole state)");
  if (!o.initial_error_text.empty() && o.objective == "l2-gain")
    throw InputError("--initial-error " + o.initial_error_text +
                     " with --objective l2-gain: expected no --initial-error (the L2 gain is "
                     "measured from x̂₀ = x₀)");
}

/// The search's settings from the flags (its box, starts and noise are the study's).
WorstCaseSettings parse_settings(const WorstCaseOptions& o) {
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
  if (o.state.empty() || o.state == "all")
    settings.state = 0;
  else if (o.state.size() == 2 && o.state[0] == 'x' && o.state[1] >= '1' && o.state[1] <= '4')
    settings.state = o.state[1] - '0';
  else
    throw InputError("--state '" + o.state + "': expected x1, x2, x3, x4 or all");
  settings.evaluations = parse_integer(o.evaluations_text, "--evaluations", 20, 10000000);
  if (!o.initial_error_text.empty())
    settings.initial_error = parse_real(o.initial_error_text, "--initial-error", 0.0);
  return settings;
}

/// The case (the campaign's first plant, scenario and measurement unless named) into the
/// request: its names and the configuration narrowed to it, validated.
void set_case(WorstCaseRequest& request, const WorstCaseOptions& o) {
  const Config& config = request.config;
  WorstCaseSettings& settings = request.settings;
  request.where.plant = o.plant.empty() ? to_string(config.campaign.plants.front()) : o.plant;
  request.where.scenario = o.scenario.empty() ? config.campaign.scenarios.front() : o.scenario;
  request.where.measurement =
      o.measurement.empty() ? to_string(config.campaign_measurements().front()) : o.measurement;
  PlantKind plant = PlantKind::Nlpv;
  try {
    plant = parse_plant(request.where.plant);
  } catch (const InvalidSetting& e) {
    throw InputError(e.for_origin("--plant"));
  }
  try {
    find_scenario(request.where.scenario, config.scenarios);
  } catch (const InvalidSetting& e) {
    throw InputError(e.for_origin("--scenario"));
  }
  const auto measurement = kMeasurementNames.find(request.where.measurement);
  if (!measurement)
    throw InputError("--measurement '" + request.where.measurement + "': expected " +
                     kMeasurementNames.choices());
  request.case_config =
      worst_case_config(config, plant, request.where.scenario, *measurement, settings);
  if (settings.objective == WorstCaseObjective::L2Gain &&
      settings.estimator != vocabulary::EstimatorId::Hinf)
    throw InputError("--objective l2-gain: expected --estimator hinf (γ bounds the H∞ observer)");
  naming_flags({"state", "evaluations", "versus", "objective", "initial_error"},
               [&] { settings.validate(); });
  request.case_config.validate();
  request.case_config.validate_for_trials();
}

/// --out: not a campaign's directory, created with fig/, its files writable.
void prepare_output_directory(const WorstCaseOptions& o) {
  require_own_output_directory(o.out_dir, "--out", OwnedOutput::WorstCase);
  require_foreign_output_directory(o.out_dir, "--out");
  std::error_code error;
  fs::create_directories(fs::path(o.out_dir) / "fig", error);
  if (error || !fs::is_directory(o.out_dir))
    throw InputError("--out " + o.out_dir + ": cannot create the directory" +
                     (error ? ": " + error.message() : ""));
  // Every file this command writes, figures included: none may be the configuration it reads.
  for (const char* name :
       {"/worst_case.json", "/history.csv", "/series.csv", "/report.md", "/report.html",
        "/fig/worst_trial.svg", "/fig/worst_trial.png", "/fig/history.svg", "/fig/history.png"})
    require_writable_file(o.out_dir + name, "--out", {o.config_path});
}

WorstCaseRequest parse_request(const WorstCaseOptions& o) {
  WorstCaseRequest request;
  request.config = o.config_path.empty() ? default_config() : load_config(o.config_path);
  if (request.config.sweep.active())
    throw InputError(request.config.source +
                     ": a sweep campaign file; the worst-case search runs one "
                     "configuration (remove [sweep] or pick a point's values)");
  request.settings = parse_settings(o);
  refuse_inapplicable_flags(o);
  if (!o.starts_text.empty()) request.starts = parse_integer(o.starts_text, "--starts", 0, 100);
  if (o.out_dir.empty()) throw InputError("--out: expected a directory path");
  set_case(request, o);
  request.certified_set = o.certified_set;
  request.campaign_dir = o.campaign_dir;
  return request;
}

/// What the report shows of the study, as plain values.
reports::WorstCaseReportInput report_input(const WorstCaseRequest& request,
                                           const WorstCaseSummary& s) {
  reports::WorstCaseReportInput in;
  in.estimator_label = vocabulary::info(s.settings.estimator).label;
  in.case_label = request.where.label();
  in.objective = to_string(s.settings.objective);
  in.seed = request.config.campaign.seed;
  in.noise_trial = s.settings.noise_trial;
  in.value = s.found.value;
  in.diverged = s.found.diverged;
  in.evaluations = s.found.history.size();
  in.found_by = s.found.found_by;
  in.payload = s.found.worst.payload.value_or(kNaN);
  in.delta_a_norm = s.delta_a_norm;
  in.uncertainty_norm = s.replay.uncertainty_norm;
  in.covered = s.replay.covered;
  in.replayed_value = s.replayed_value;
  in.estimators = s.setup.estimators;
  in.samples = static_cast<std::size_t>(s.replay.samples);
  if (const RankedTrial* worst = s.monte_carlo.worst())
    in.monte_carlo =
        reports::WorstCaseMonteCarlo{request.campaign_dir, s.monte_carlo.trials, worst->value,
                                     worst->trial, s.replayed_monte_carlo_max};
  if (s.settings.objective == WorstCaseObjective::L2Gain)
    in.certificate = reports::WorstCaseCertificate{
        s.replay.covered,        s.certificate.violation, s.replay.uncertainty_norm,
        s.setup.certified_L_phi, s.setup.gamma,           s.replay.l2_gain};
  return in;
}

void run_worst_case(const WorstCaseOptions& o) {
  WorstCaseRequest request = parse_request(o);
  // The campaign is read (and its integrity checked) before --out exists: a refused
  // campaign leaves no directory behind.
  if (!request.campaign_dir.empty()) study::ResultReader::open_directory(request.campaign_dir);
  prepare_output_directory(o);
  if (!o.trial_text.empty())
    request.noise_trial =
        static_cast<std::uint64_t>(parse_integer(o.trial_text, "--trial", 0, kMaxTrials - 1));
  const WorstCaseSummary summary = run_worst_case_study(request);

  const std::string& dir = o.out_dir;
  write_file_atomically(dir + "/worst_case.json", summary.json.dump(2) + "\n", "--out");
  write_file_atomically(dir + "/history.csv", summary.history_csv, "--out");
  write_file_atomically(dir + "/series.csv", summary.series_csv, "--out");
  const reports::WorstCaseReportInput input = report_input(request, summary);
  reports::draw_worst_case_figures(input, dir);
  const reports::WorstCaseReport report = reports::worst_case_report(input);
  write_file_atomically(dir + "/report.md", report.markdown, "--out");
  write_file_atomically(dir + "/report.html", report.html, "--out");

  std::cout << report.verdict << "\n";
  if (!report.certificate_line.empty()) std::cout << report.certificate_line << "\n";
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
