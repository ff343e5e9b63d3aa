// hinfmc trial: one seeded trial of a scenario on a plant, with its series, figure and table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/config/setting_names.hpp"
#include "hinfmc/model/calibration.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/model/trial.hpp"
#include "hinfmc/reports/trial_figure.hpp"
#include "hinfmc/vocabulary/metric_table.hpp"
#include "hinfmc/vocabulary/series.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

namespace fs = std::filesystem;

struct TrialOptions {
  std::string scenario = "paper-1";
  std::string plant = "nlpv";
  std::string seed_text = "1";
  std::string config_path;
  std::string out_dir;
};

Json metrics_json(const EstimatorOutcome& outcome) {
  Json metrics;
  for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
    Json values = Json::array();
    for (double v : outcome.metrics[m.id]) values.push_back(json_number(v));
    metrics[m.name] = values;
  }
  return metrics;
}

/// The paper's table layout: per state, every metric of every estimator the trial ran.
std::string paper_table(const TrialResult& r) {
  std::ostringstream out;
  // Each metric's columns are as wide as its longest title, and always separated by a space.
  std::vector<int> width;
  for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
    std::size_t widest = 15;
    for (const EstimatorOutcome& o : r.outcomes)
      widest = std::max(widest, std::string(m.label).size() + 1 +
                                    std::string(vocabulary::info(o.estimator).label).size());
    width.push_back(static_cast<int>(widest));
  }
  out << std::fixed << "State |";
  for (std::size_t k = 0; k < vocabulary::kMetricCount; ++k) {
    const vocabulary::MetricInfo& m = vocabulary::kMetrics[k];
    for (const EstimatorOutcome& o : r.outcomes)
      out << ' ' << std::setw(width[k])
          << (std::string(m.label) + " " + vocabulary::info(o.estimator).label);
    out << " |";
  }
  out << "\n";
  for (std::size_t j = 0; j < 4; ++j) {
    out << "x" << j + 1 << "    |";
    for (std::size_t k = 0; k < vocabulary::kMetricCount; ++k) {
      const vocabulary::MetricInfo& m = vocabulary::kMetrics[k];
      for (const EstimatorOutcome& o : r.outcomes)
        out << ' ' << std::setprecision(m.digits) << std::setw(width[k]) << o.metrics[m.id][j];
      out << " |";
    }
    out << "\n";
  }
  return out.str();
}

void run_trial_command(const TrialOptions& options) {
  const Config config =
      options.config_path.empty() ? default_config() : load_config(options.config_path);
  Scenario scenario;
  try {
    scenario = find_scenario(options.scenario, config.scenarios);
  } catch (const InvalidSetting& error) {
    throw InputError(error.for_origin("--scenario"));
  }
  PlantKind plant;
  try {
    plant = parse_plant(options.plant);
  } catch (const InvalidSetting& error) {
    throw InputError(error.for_origin("--plant"));
  }
  const std::uint64_t seed = parse_seed(options.seed_text, "--seed");
  if (options.out_dir.empty()) throw InputError("--out: expected a directory path");
  require_own_output_directory(options.out_dir, "--out", OwnedOutput::Trial);
  require_foreign_output_directory(options.out_dir, "--out");
  std::error_code error;
  fs::create_directories(options.out_dir, error);
  if (error || !fs::is_directory(options.out_dir))
    throw InputError("--out " + options.out_dir + ": cannot create the directory" +
                     (error ? ": " + error.message() : ""));
  const std::string dir = fs::path(options.out_dir).string();
  // Every file this command writes, figures included: none may be the configuration it reads.
  for (const char* name : {"/trial.json", "/series.csv", "/trial.svg", "/trial.png"})
    require_writable_file(dir + name, "--out", {options.config_path});

  // A calibrated observer gets its design from the calibration, not from [synthesis] as is.
  const bool fixed_design =
      runs_hinf(config) && config.settings<HinfSettings>().tuning_mode == HinfTuning::Fixed;
  const DesignedObserver observer =
      fixed_design ? design_observer(config, config.synthesis.measurement, scenario.phi_gain)
                   : vertices_only(config);
  TrialSetup setup = make_trial_setup(config, scenario, plant, observer);
  Json calibration = nullptr;
  double L_f = observer.L_f;
  if (needs_calibration(config)) {
    const CalibrationOutcome calibrated = Calibrator(config).calibrate(setup, scenario.phi_gain);
    calibration = calibrated.record;
    if (calibrated.hinf_design) L_f = calibrated.hinf_design->L_f;
  }
  TrialWorkspace workspace{sim::Arm(config.arm)};

  // Streamed to the file as the trial runs: a long trial's series is never held in memory.
  AtomicFile series(dir + "/series.csv", "--out");
  std::ostream& csv = series.stream();
  const Eigen::Index p = output_matrix(config.synthesis.measurement).rows();
  // The series columns of the vocabulary for the estimators this trial runs, then ρ and y.
  const std::vector<std::string>& columns = vocabulary::series_columns();
  csv << columns[vocabulary::kSeriesTime];
  for (int j = 0; j < 4; ++j) csv << ',' << columns[vocabulary::series_truth(j)];
  for (vocabulary::EstimatorId e : setup.estimators)
    for (int j = 0; j < 4; ++j) csv << ',' << columns[vocabulary::series_estimate(e, j)];
  csv << ",rho";
  for (Eigen::Index i = 0; i < p; ++i) csv << ",y" << i + 1;
  csv << '\n';
  const auto sample_row = [&](const Sample& s) {
    csv << full_precision(s.t);
    for (int j = 0; j < 4; ++j) csv << ',' << full_precision(s.x[j]);
    for (vocabulary::EstimatorId e : setup.estimators)
      for (int j = 0; j < 4; ++j)
        csv << ',' << full_precision((*s.estimates[vocabulary::index_of(e)])[j]);
    csv << ',';
    csv << full_precision(s.rho);
    for (Eigen::Index i = 0; i < s.y.size(); ++i) {
      csv << ',';
      csv << full_precision(s.y[i]);
    }
    csv << '\n';
  };
  // The scenario driving the true state out of its envelope is named as such (exit 2).
  const TrialResult result = [&] {
    try {
      return run_trial(setup, seed, 0, workspace, sample_row);
    } catch (const PlantLeftEnvelope& left) {
      throw InputError("--scenario " + scenario.name + " --seed " + std::to_string(seed) + ": " +
                       left.what());
    }
  }();

  Json out;
  out["scenario"] = scenario.name;
  out["plant"] = to_string(plant);
  out["seed"] = seed;
  out["trial_index"] = 0;
  out["payload"] = result.payload;
  out["delta_a_norm"] = result.delta_a_norm;
  out["gamma"] = runs_hinf(config) ? Json(setup.gamma) : Json(nullptr);
  out["L_f"] = L_f;
  out["measure"] = to_string(config.synthesis.measurement);
  out["ekf_variant"] = kEkfVariantNames.name(config.settings<EkfSettings>().variant);
  out["calibration"] = calibration;
  out["samples"] = result.samples;
  for (const EstimatorOutcome& o : result.outcomes) {
    const std::string name = vocabulary::info(o.estimator).name;
    out["metrics"][name] = metrics_json(o);
    out[vocabulary::kDivergedColumn][name] = o.diverged;
    out[vocabulary::kDivergedAtColumn][name] = o.diverged ? Json(o.diverged_at) : Json(false);
  }
  out["l2_gain"] = json_number(result.l2_gain);
  out["config"] = config.source;

  series.commit();
  write_file_atomically(dir + "/trial.json", out.dump(2) + "\n", "--out");
  reports::plot_trial_series(
      dir + "/series.csv", dir + "/trial",
      scenario.name + ", " + to_string(plant) + " plant, seed " + std::to_string(seed),
      setup.estimators, static_cast<std::size_t>(result.samples));

  std::cout << "Trial: scenario " << scenario.name << ", plant " << to_string(plant) << ", seed "
            << seed << ", payload " << result.payload << " kg, ||dA|| " << result.delta_a_norm
            << ", gamma " << observer.gamma << "\n"
            << paper_table(result);
  for (const EstimatorOutcome& o : result.outcomes)
    if (o.diverged)
      std::cout << vocabulary::info(o.estimator).label << " diverged at t = " << o.diverged_at
                << " s\n";
  std::cout << "wrote " << dir << "/trial.json, series.csv, trial.png, trial.svg\n";
}

}  // namespace

void add_trial(CLI::App& app) {
  auto options = std::make_shared<TrialOptions>();
  CLI::App* sub = app.add_subcommand(
      "trial",
      "Run one seeded trial (the configuration's estimators) and write its series and figure");
  sub->add_option("--scenario", options->scenario,
                  "paper-1 (default), paper-2 or a [scenario.NAME]");
  sub->add_option("--plant", options->plant, kPlantNames.choices() + " (default nlpv)");
  sub->add_option("--seed", options->seed_text, "Seed (unsigned 64-bit integer, default 1)");
  sub->add_option("--config", options->config_path, "Configuration file (TOML)");
  sub->add_option("--out", options->out_dir, "Output directory")->required();
  sub->callback([options] { run_trial_command(*options); });
}

}  // namespace hinfmc::cli
