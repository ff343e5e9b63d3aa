// hinfmc trial: one seeded trial of a scenario on a plant, with its series, figure and table.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "reports/trial_figure.hpp"
#include "study/argument_parsing.hpp"
#include "study/commands.hpp"
#include "study/config.hpp"
#include "study/design.hpp"
#include "study/errors.hpp"
#include "study/output.hpp"
#include "study/trial.hpp"

namespace hinfmc::study {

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
  auto array = [](const std::array<double, 4>& values) {
    Json a = Json::array();
    for (double v : values) a.push_back(json_number(v));
    return a;
  };
  return {{"rmse", array(outcome.metrics.rmse)},
          {"nrmse", array(outcome.metrics.nrmse)},
          {"r2", array(outcome.metrics.r2)}};
}

std::string paper_table(const TrialResult& r) {
  std::ostringstream out;
  out << std::fixed;
  out << "State |      RMSE H∞        EKF | NRMSE(%) H∞     EKF |     R² H∞        EKF\n";
  for (int j = 0; j < 4; ++j) {
    out << "x" << j + 1 << "    | " << std::setprecision(4) << std::setw(12)
        << r.hinf.metrics.rmse[j] << std::setw(11) << r.ekf.metrics.rmse[j] << " | "
        << std::setprecision(2) << std::setw(11) << r.hinf.metrics.nrmse[j] << std::setw(8)
        << r.ekf.metrics.nrmse[j] << " | " << std::setprecision(4) << std::setw(9)
        << r.hinf.metrics.r2[j] << std::setw(11) << r.ekf.metrics.r2[j] << "\n";
  }
  return out.str();
}

void run_trial_command(const TrialOptions& options) {
  const Config config =
      options.config_path.empty() ? default_config() : load_config(options.config_path);
  const Scenario scenario = find_scenario(options.scenario, config.scenarios);
  PlantKind plant;
  try {
    plant = parse_plant(options.plant);
  } catch (const InputError&) {
    throw InputError("--plant '" + options.plant + "': expected nlpv or multibody");
  }
  const std::uint64_t seed = parse_seed(options.seed_text, "--seed");
  if (options.out_dir.empty()) throw InputError("--out: expected a directory path");
  std::error_code error;
  fs::create_directories(options.out_dir, error);
  if (error || !fs::is_directory(options.out_dir))
    throw InputError("--out " + options.out_dir + ": cannot create the directory" +
                     (error ? ": " + error.message() : ""));
  const std::string dir = fs::path(options.out_dir).string();
  require_writable_file(dir + "/trial.json", "--out");

  const DesignedObserver observer =
      design_observer(config, config.synthesis.measurement, scenario.phi_gain);
  const TrialSetup setup = make_trial_setup(config, scenario, plant, observer);
  TrialWorkspace workspace{sim::Arm(config.arm)};

  std::ostringstream csv;
  const Eigen::Index p = output_matrix(config.synthesis.measurement).rows();
  csv << "t,x1,x2,x3,x4,hinf_x1,hinf_x2,hinf_x3,hinf_x4,ekf_x1,ekf_x2,ekf_x3,ekf_x4,rho";
  for (Eigen::Index i = 0; i < p; ++i) csv << ",y" << i + 1;
  csv << '\n';
  const TrialResult result = run_trial(setup, seed, 0, workspace, [&](const Sample& s) {
    csv << full_precision(s.t);
    for (const sim::State* v : {&s.x, &s.hinf, &s.ekf})
      for (int j = 0; j < 4; ++j) {
        csv << ',';
        csv << full_precision((*v)[j]);
      }
    csv << ',';
    csv << full_precision(s.rho);
    for (Eigen::Index i = 0; i < s.y.size(); ++i) {
      csv << ',';
      csv << full_precision(s.y[i]);
    }
    csv << '\n';
  });

  Json out;
  out["scenario"] = scenario.name;
  out["plant"] = to_string(plant);
  out["seed"] = seed;
  out["trial_index"] = 0;
  out["payload"] = result.payload;
  out["delta_a_norm"] = result.delta_a_norm;
  out["gamma"] = observer.gamma;
  out["L_f"] = observer.L_f;
  out["measure"] = to_string(config.synthesis.measurement);
  out["ekf_variant"] = config.ekf.variant == sim::EkfVariant::Paper ? "paper" : "consistent";
  out["samples"] = result.samples;
  out["metrics"] = {{"hinf", metrics_json(result.hinf)}, {"ekf", metrics_json(result.ekf)}};
  auto divergence = [](const EstimatorOutcome& o) {
    return o.diverged ? Json(o.diverged_at) : Json(false);
  };
  out["diverged"] = {{"hinf", result.hinf.diverged}, {"ekf", result.ekf.diverged}};
  out["diverged_at"] = {{"hinf", divergence(result.hinf)}, {"ekf", divergence(result.ekf)}};
  out["l2_gain"] = json_number(result.l2_gain);
  out["config"] = config.source;

  write_file_atomically(dir + "/series.csv", csv.str(), "--out");
  write_file_atomically(dir + "/trial.json", out.dump(2) + "\n", "--out");
  reports::plot_trial_series(
      dir + "/series.csv", dir + "/trial",
      scenario.name + ", " + to_string(plant) + " plant, seed " + std::to_string(seed));

  std::cout << "Trial: scenario " << scenario.name << ", plant " << to_string(plant) << ", seed "
            << seed << ", payload " << result.payload << " kg, ||dA|| " << result.delta_a_norm
            << ", gamma " << observer.gamma << "\n"
            << paper_table(result);
  if (result.hinf.diverged)
    std::cout << "H∞ observer diverged at t = " << result.hinf.diverged_at << " s\n";
  if (result.ekf.diverged) std::cout << "EKF diverged at t = " << result.ekf.diverged_at << " s\n";
  std::cout << "wrote " << dir << "/trial.json, series.csv, trial.png, trial.svg\n";
}

}  // namespace

void add_trial(CLI::App& app) {
  auto options = std::make_shared<TrialOptions>();
  CLI::App* sub = app.add_subcommand(
      "trial",
      "Run one seeded trial (H-infinity observer and EKF) and write its series and figure");
  sub->add_option("--scenario", options->scenario,
                  "paper-1 (default), paper-2 or a [scenario.NAME]");
  sub->add_option("--plant", options->plant, "nlpv (default) or multibody");
  sub->add_option("--seed", options->seed_text, "Seed (unsigned 64-bit integer, default 1)");
  sub->add_option("--config", options->config_path, "Configuration file (TOML)");
  sub->add_option("--out", options->out_dir, "Output directory")->required();
  sub->callback([options] { run_trial_command(*options); });
}

}  // namespace hinfmc::study
