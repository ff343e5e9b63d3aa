// hinfmc reproduce: the paper's scenarios 1 and 2 with the paper-faithful settings and with
// the rigorous ones, as two seeded campaigns, and the reproduction report comparing both
// with the paper's Tables 1 and 2.
//
// Paper-faithful: C = I, LMI (21) (formulation "paper") with L_f = 1.289 and L_φ = 0.09,
// normalized by P ⪰ I and constrained to the Euler disk (without a normalization (21) is
// unbounded; without the disk the sampled observer diverges), the EKF exactly as printed,
// the paper's noise, an Euler-stepped nlpv plant (the paper's MATLAB loop), ΔA with
// ‖ΔA‖₂ ≤ 0.09 and no payload change (the paper has none).
// Rigorous: the bounded-real LMI with the exact L_f = 0.5 of Φ = 0.5 sin(x), the disk, the
// consistent EKF and the RK4 plant; the same uncertainty and seeds.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include "reports/reproduction.hpp"
#include "study/argument_parsing.hpp"
#include "study/campaign_report_input.hpp"
#include "study/campaign_runner.hpp"
#include "study/campaign_summary.hpp"
#include "study/commands.hpp"
#include "study/config.hpp"
#include "study/design.hpp"
#include "study/errors.hpp"
#include "study/output.hpp"
#include "study/result_store.hpp"
#include "synthesis/json.hpp"

namespace hinfmc::study {

namespace {

namespace fs = std::filesystem;

struct ReproduceOptions {
  std::string out_dir;
  std::string trials_text = "200";
  std::string seed_text = "1";
  std::string threads_text;
};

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
  return config;
}

Config faithful_config(std::int64_t trials, std::uint64_t seed) {
  Config config = base_config(trials, seed);
  config.campaign.name = "reproduce-paper-faithful";
  config.synthesis.formulation = synthesis::Formulation::Paper;
  config.synthesis.L_f = 1.289;
  config.synthesis.P_at_least_identity = true;
  config.synthesis.disk = true;
  config.ekf.variant = sim::EkfVariant::Paper;
  config.nlpv_integrator = sim::PlantIntegrator::Euler;
  return config;
}

Config rigorous_config(std::int64_t trials, std::uint64_t seed) {
  Config config = base_config(trials, seed);
  config.campaign.name = "reproduce-rigorous";
  config.synthesis.formulation = synthesis::Formulation::BoundedReal;
  config.synthesis.L_f = 0.5;
  config.synthesis.disk = true;
  config.ekf.variant = sim::EkfVariant::Consistent;
  config.nlpv_integrator = sim::PlantIntegrator::RungeKutta4;
  return config;
}

/// Runs one campaign into dir and gathers what the reproduction needs from its database.
reports::ReproducedSettings run_settings(const Config& config, const std::string& label,
                                         const std::string& description, const fs::path& dir,
                                         int threads) {
  RunOptions options;
  options.out_dir = dir.string();
  options.quiet = true;
  options.threads = threads;
  run_campaign(config, options);
  write_summary(dir.string());
  write_report(dir.string());
  reports::ReproducedSettings settings;
  settings.label = label;
  settings.description = description;
  settings.campaign_dir = dir.filename().string();
  auto db = open_results_read_only(results_database_path(dir.string()));
  settings.summary = summarize_campaign(*db);
  const CampaignRecord campaign = read_campaign(*db);
  settings.design = OrderedJson::parse(campaign.design_json).at(0);
  Statement s(*db,
              "SELECT scenario, estimator, state, rmse, nrmse, r2 FROM metrics WHERE trial = 0 "
              "ORDER BY scenario, estimator, state");
  while (s.step()) {
    OrderedJson& cell = settings.seeded_run[s.text(0)][s.text(1)];
    for (const char* metric : {"rmse", "nrmse", "r2"})
      if (!cell.contains(metric)) cell[metric] = OrderedJson::array();
    cell["rmse"].push_back(json_number(s.real(3)));
    cell["nrmse"].push_back(json_number(s.real(4)));
    cell["r2"].push_back(json_number(s.real(5)));
  }
  return settings;
}

double max_gain_norm(const synthesis::SynthesisResult& result) {
  double worst = 0;
  if (result.certified())
    for (const Eigen::MatrixXd& L : result.gains()) worst = std::max(worst, L.norm());
  return worst;
}

void run_reproduce(const ReproduceOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t trials = parse_integer(o.trials_text, "--trials", 2, 1000000);
  const std::uint64_t seed = parse_seed(o.seed_text, "--seed");
  const int threads = o.threads_text.empty()
                          ? 0
                          : static_cast<int>(parse_integer(o.threads_text, "--threads", 1, 1024));
  if (o.out_dir.empty()) throw InputError("--out: expected a directory path");
  const fs::path out(o.out_dir);
  for (const char* sub : {"paper-faithful", "rigorous"})
    if (fs::exists(out / sub / "results.sqlite"))
      throw InputError("--out " + o.out_dir + ": " + (out / sub).string() +
                       " already holds a campaign; choose another --out");
  std::error_code error;
  fs::create_directories(out, error);
  if (error || !fs::is_directory(out))
    throw InputError("--out " + o.out_dir + ": cannot create the directory");

  reports::ReproductionInput input;
  input.seed = seed;
  input.trials = trials;
  const Config faithful = faithful_config(trials, seed);
  const Config rigorous = rigorous_config(trials, seed);
  input.faithful = run_settings(
      faithful, "paper-faithful",
      "LMI (21) as printed with L_f = 1.289, L_φ = 0.09, C = I, normalized by P ⪰ I and "
      "constrained to the Euler disk (r = 0.9/Δt); EKF exactly as printed (§3.5); Euler-stepped "
      "nlpv plant; ω, v as in §4.1; ΔA constant with ‖ΔA‖₂ ≤ 0.09; no payload change.",
      out / "paper-faithful", threads);
  input.rigorous = run_settings(
      rigorous, "rigorous",
      "Bounded-real LMI (DESIGN.md §2b) with the exact L_f = 0.5 of Φ = 0.5 sin(x), C = I, "
      "Euler disk; consistent EKF (Bu, exact Jacobian); RK4 nlpv plant; same noise, ΔA and seeds.",
      out / "rigorous", threads);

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
  input.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  reports::write_reproduction(input, out.string());
  std::cout << "reproduce: " << trials << " trials per scenario in " << input.seconds << " s; "
            << (out / "reproduction.html").string() << " (and reproduction.md; "
            << "campaigns in paper-faithful/ and rigorous/)\n";
}

}  // namespace

void add_reproduce(CLI::App& app) {
  auto o = std::make_shared<ReproduceOptions>();
  CLI::App* sub = app.add_subcommand(
      "reproduce", "Reproduce the paper's Tables 1 and 2 (paper-faithful and rigorous settings)");
  sub->add_option("--out", o->out_dir, "Output directory")->required();
  sub->add_option("--trials", o->trials_text, "Monte Carlo trials per scenario (default 200)");
  sub->add_option("--seed", o->seed_text, "Campaign seed (default 1)");
  sub->add_option("--threads", o->threads_text, "OpenMP threads (default: all cores)");
  sub->callback([o] { run_reproduce(*o); });
}

}  // namespace hinfmc::study
