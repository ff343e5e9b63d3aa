// hinfmc synth: certified H∞ observer gains for the configured arm polytope.
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/argument_parsing.hpp"
#include "cli/commands.hpp"
#include "study/config.hpp"
#include "study/design.hpp"
#include "study/errors.hpp"
#include "study/output.hpp"
#include "study/setting_names.hpp"
#include "synthesis/json.hpp"
#include "synthesis/sdpa.hpp"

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
};

void run_synth(const SynthOptions& options) {
  Config config = options.config_path.empty() ? default_config() : load_config(options.config_path);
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
  require_writable_file(options.json_path, "--json");
  if (!options.sdpa_path.empty()) require_writable_file(options.sdpa_path, "--export-sdpa");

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
    throw SynthesisFailure("no certified gains (" + synthesis::to_string(result.solver.status) +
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
  sub->add_option("--export-sdpa", options->sdpa_path, "Also write the LMI problem as SDPA .dat-s");
  sub->callback([options] { run_synth(*options); });
}

}  // namespace hinfmc::cli
