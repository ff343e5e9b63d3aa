// hinfmc synth: certified H∞ observer gains for the configured arm polytope.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <utility>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/config/setting_names.hpp"
#include "hinfmc/model/design.hpp"
#include "hinfmc/synthesis/json.hpp"
#include "hinfmc/synthesis/sdpa.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

struct SynthOptions {
  std::string config_path;
  std::string formulation;
  std::string measure;
  std::string disk;
  std::string lf;
  std::string json_path;
  std::string sdpa_path;
  std::string kappa;
  std::string alpha;
  bool normalize = false;
  bool max_lphi = false;
};

/// synth --max-lphi: the certified region, as JSON and a table.
void run_certified_region(const Config& config, const SynthOptions& options) {
  const SynthesisSettings& s = config.synthesis;
  const double phi_gain = Scenario{}.phi_gain;
  const CertifiedRegion region = certified_region(config, s.measurement, phi_gain);
  Json steps = Json::array();
  for (const CertifiedRegionStep& step : region.steps)
    steps.push_back({{"L_phi", step.L_phi},
                     {"certified", step.certified},
                     {"gamma", json_number(step.gamma)},
                     {"status", step.status}});
  Json out;
  out["config"] = config.source;
  out["formulation"] = kFormulationNames.name(s.formulation);
  out["measure"] = to_string(s.measurement);
  out["depends_on_L_phi"] = region.depends_on_L_phi;
  out["max_L_phi"] = region.found ? Json(region.max_L_phi) : Json(nullptr);
  out["gamma_at_max"] = region.found ? Json(region.gamma) : Json(nullptr);
  out["at_search_limit"] = region.at_search_limit;
  out["steps"] = steps;
  out["payload_range"] = {region.payload_lo, region.payload_hi};
  out["covered_payload"] =
      region.found ? Json({json_number(region.covered_lo), json_number(region.covered_hi)})
                   : Json(nullptr);
  out["covers_payload_range"] = region.covers_range;
  out["note"] = region.note;
  write_file_atomically(options.json_path, out.dump(2) + "\n", "--json");
  std::cout << "certified region, " << kFormulationNames.name(s.formulation)
            << " formulation, C = " << to_string(s.measurement) << ": " << region.note << "\n";
  if (!region.depends_on_L_phi) {
    std::cout << "wrote " << options.json_path << "\n";
    return;
  }
  std::cout << "      L_phi  certified        gamma  status\n";
  for (const CertifiedRegionStep& step : region.steps) {
    char line[160];
    std::snprintf(line, sizeof line, "%11.5g  %9s  %11.5g  %s\n", step.L_phi,
                  step.certified ? "yes" : "no", step.gamma, step.status.c_str());
    std::cout << line;
  }
  if (!region.found)
    throw SynthesisFailure("no certified design for any L_phi >= 1e-6; details in " +
                           options.json_path);
  std::cout << "largest certified L_phi = " << region.max_L_phi
            << (region.at_search_limit ? " (the search's limit)" : "")
            << ", gamma = " << region.gamma << "; payload interval covered [" << region.covered_lo
            << ", " << region.covered_hi << "] kg of [" << region.payload_lo << ", "
            << region.payload_hi << "]" << (region.covers_range ? " (the whole range)" : "")
            << "; wrote " << options.json_path << "\n";
}

void run_synth(const SynthOptions& options) {
  Config config = options.config_path.empty() ? default_config() : load_config(options.config_path);
  // A campaign designs for its tuning conditions ([calibration] conditions: what the designer
  // was told); so does synth, whose payload range and certified region are then the campaign's.
  config.uncertainty = config.tuning_uncertainty();
  SynthesisSettings& s = config.synthesis;
  if (!options.formulation.empty()) {
    try {
      s.formulation = kFormulationNames.parse(options.formulation, "formulation");
    } catch (const InvalidSetting& error) {
      throw InputError(error.for_origin("--formulation"));
    }
  }
  if (!options.measure.empty()) {
    try {
      s.measurement = kMeasurementNames.parse(options.measure, "measure");
    } catch (const InvalidSetting& error) {
      throw InputError(error.for_origin("--measure"));
    }
  }
  if (!options.disk.empty()) {
    if (options.disk != "on" && options.disk != "off")
      throw InputError("--disk '" + options.disk + "': expected on or off");
    s.disk = options.disk == "on";
  }
  if (!options.lf.empty()) {
    if (options.lf == "estimate")
      s.L_f.reset();
    else
      s.L_f = parse_real(options.lf, "--lf", 0.0);
  }
  if (!options.kappa.empty()) {
    s.kappa = parse_real(options.kappa, "--kappa", 0.0);
    if (*s.kappa == 0)
      throw InputError("--kappa '" + options.kappa + "': expected a gain bound > 0");
  }
  if (!options.alpha.empty()) s.alpha = parse_real(options.alpha, "--alpha", 0.0);
  if (options.normalize) s.P_at_least_identity = true;
  // The flags' values are checked by the same rules as the file's, named as the flags.
  try {
    s.validate();
  } catch (const InvalidSetting& error) {
    static const std::pair<const char*, const char*> kFlags[] = {
        {"L_f", "--lf"}, {"alpha", "--alpha"}, {"kappa", "--kappa"}};
    for (const auto& [field, flag] : kFlags)
      if (error.field == field) throw InputError(error.for_origin(flag));
    throw;
  }
  require_writable_file(options.json_path, "--json", {options.config_path});
  if (!options.sdpa_path.empty()) {
    require_writable_file(options.sdpa_path, "--export-sdpa", {options.config_path});
    if (same_file(options.sdpa_path, options.json_path))
      throw InputError("--export-sdpa " + options.sdpa_path +
                       ": is also the --json file; expected a file of its own");
  }
  if (options.max_lphi) {
    if (!options.sdpa_path.empty())
      throw InputError("--export-sdpa: not with --max-lphi (many problems are solved)");
    run_certified_region(config, options);
    return;
  }

  const double phi_gain = Scenario{}.phi_gain;
  const synthesis::SynthesisProblem problem = make_problem(config, s.measurement, phi_gain);
  const synthesis::SynthesisResult result = synthesis::synthesize(problem);
  if (result.solver.status == synthesis::SolverStatus::InvalidProblem)
    throw InputError("synthesis problem rejected: " + result.solver.reason);

  Json out = Json::parse(synthesis::to_json(result).dump());
  out["config"] = config.source;
  out["L_f_source"] = s.L_f ? "given" : "estimated for Phi = 0.5 sin(x) (Jacobian norm)";
  out["lipschitz"] = Json::parse(to_json(estimate_lipschitz(config, phi_gain)).dump());
  out["sdpa_objective"] = synthesis::to_string(result.objective);
  write_file_atomically(options.json_path, out.dump(2) + "\n", "--json");
  if (!options.sdpa_path.empty()) {
    std::ostringstream sdpa;
    synthesis::write_sdpa(result.lmi, synthesis::SolverOptions{}.margin, sdpa);
    write_file_atomically(options.sdpa_path, sdpa.str(), "--export-sdpa");
  }

  std::cout << synthesis::to_string(problem.formulation)
            << " synthesis, C = " << to_string(s.measurement) << ", disk "
            << (s.disk ? "on" : "off") << ", L_f = " << problem.L_f << ": "
            << result.solver.BriefReport() << '\n';
  if (!result.certified())
    throw SynthesisFailure(synthesis_origin(config, problem, s.measurement) +
                           ": no certified gains (" + synthesis::to_string(result.solver.status) +
                           "): " + result.solver.reason + "; details in " + options.json_path);
  std::cout << "gamma = " << result.gamma << ", certified; wrote " << options.json_path << '\n';
}

}  // namespace

void add_synth(CLI::App& app) {
  auto options = std::make_shared<SynthOptions>();
  CLI::App* sub = app.add_subcommand(
      "synth", "Synthesize certified polytopic H-infinity observer gains by Ipopt-solved LMIs");
  sub->add_option("--config", options->config_path, "Configuration file (TOML)");
  sub->add_option("--formulation", options->formulation,
                  kFormulationNames.choices() + " (default: the file's, else bounded-real)");
  sub->add_option("--measure", options->measure,
                  kMeasurementNames.choices() + " (full: C = I; default: the file's, else full)");
  sub->add_option("--disk", options->disk, "on (default) or off: Euler-stability disk region");
  sub->add_option("--lf", options->lf, "Lipschitz constant L_f, or 'estimate' (default)");
  sub->add_option("--kappa", options->kappa, "Gain bound ||Y_i||_2 <= kappa (paper formulation)");
  sub->add_flag("--normalize", options->normalize, "Normalization P >= I (paper formulation)");
  sub->add_option("--alpha", options->alpha, "Guaranteed decay rate alpha >= 0 (1/s)");
  sub->add_option("--json", options->json_path, "Output JSON file")->required();
  sub->add_flag("--max-lphi", options->max_lphi,
                "Find the largest L_phi with a certified design (bisection, gamma along the way) "
                "and the payload interval it covers");
  sub->add_option("--export-sdpa", options->sdpa_path, "Also write the LMI problem as SDPA .dat-s");
  sub->callback([options] { run_synth(*options); });
}

}  // namespace hinfmc::cli
