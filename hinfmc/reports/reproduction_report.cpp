#include "hinfmc/reports/reproduction_report.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/reports/document.hpp"
#include "hinfmc/reports/paper_tables_data.hpp"

namespace hinfmc::reports {

namespace {

std::string fmt(double value, const char* format = "%.4g") {
  if (!std::isfinite(value)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

using vocabulary::EstimatorId;
using vocabulary::info;
using vocabulary::MetricId;

/// The paper's tables have one column per estimator, H∞ then EKF, for each metric.
constexpr EstimatorId kPaperColumns[2] = {EstimatorId::Hinf, EstimatorId::Ekf};

/// The Monte Carlo cell of the reproduction (the nlpv plant, as the paper simulates).
const vocabulary::GroupCell* find_group(const vocabulary::CampaignSummary& summary,
                                        const std::string& scenario, EstimatorId estimator,
                                        int state, MetricId metric) {
  return summary.group({"nlpv", scenario}, estimator, state, metric);
}

double value_of(const OrderedJson& j) {
  return j.is_number() ? j.get<double>() : NAN;
}

double mean_of(const vocabulary::GroupCell* g) {
  return g ? g->stats.mean : NAN;
}

/// The seeded run's value of one cell, NaN when it is not stored.
double seeded_value(const ReproducedSettings& settings, const std::string& scenario,
                    EstimatorId estimator, int state, MetricId metric) {
  for (const vocabulary::TrialRow& row : settings.seeded_run)
    if (row.plant == "nlpv" && row.scenario == scenario && row.estimator == estimator &&
        row.state == state)
      return row.value(metric);
  return NAN;
}

/// The paper's value of a metric in one row of its tables, for the estimator in `column`.
double paper_value(const OrderedJson& row, MetricId metric, std::size_t column) {
  return row[info(metric).name][column].get<double>();
}

/// Paper | seeded | MC mean ± CI | inside, for both estimators, one row per state × metric.
void reproduction_table(Document& doc, const OrderedJson& paper_table,
                        const ReproducedSettings& settings) {
  const std::string scenario = paper_table["scenario"];
  Table t{"",
          {"State", "Metric", "H∞ paper", "H∞ seeded run", "H∞ MC mean ± 95 % CI", "H∞ inside",
           "EKF paper", "EKF seeded run", "EKF MC mean ± 95 % CI", "EKF inside"},
          {}};
  for (const auto& row : paper_table["rows"]) {
    const int state = row["state"];
    for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
      if (!row.contains(m.name)) continue;  // a metric the paper does not print
      std::vector<std::string> cells = {"x" + std::to_string(state), m.label};
      for (std::size_t e = 0; e < 2; ++e) {
        const EstimatorId estimator = kPaperColumns[e];
        const double paper = paper_value(row, m.id, e);
        const double single = seeded_value(settings, scenario, estimator, state, m.id);
        const vocabulary::GroupCell* g =
            find_group(settings.summary, scenario, estimator, state, m.id);
        const double mean = g ? g->stats.mean : NAN;
        const double ci = g ? g->stats.ci95 : NAN;
        cells.push_back(fmt(paper));
        cells.push_back(fmt(single));
        cells.push_back(fmt(mean) + " ± " + fmt(ci, "%.2g"));
        cells.push_back(std::isfinite(mean) && std::isfinite(ci)
                            ? (std::abs(paper - mean) <= ci ? "yes" : "no")
                            : "n/a");
      }
      t.rows.push_back(std::move(cells));
    }
  }
  doc.table(std::move(t));
}

int count_inside(const OrderedJson& paper_table, const ReproducedSettings& settings, int& total) {
  int inside = 0;
  for (const auto& row : paper_table["rows"])
    for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
      for (std::size_t e = 0; e < 2 && row.contains(m.name); ++e) {
        const vocabulary::GroupCell* g =
            find_group(settings.summary, paper_table["scenario"].get<std::string>(),
                       kPaperColumns[e], row["state"].get<int>(), m.id);
        if (!g) continue;
        ++total;
        inside += std::abs(paper_value(row, m.id, e) - g->stats.mean) <= g->stats.ci95;
      }
  return inside;
}

std::string matrix_text(const OrderedJson& M) {
  std::ostringstream out;
  for (const auto& row : M) {
    for (const auto& v : row) {
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%11.4f", v.get<double>());
      out << buffer;
    }
    out << '\n';
  }
  return out.str();
}

double max_gain_norm(const OrderedJson& design) {
  double worst = NAN;
  for (const auto& L : design["L"]) {
    double frobenius = 0;
    for (const auto& row : L)
      for (const auto& v : row) frobenius += v.get<double>() * v.get<double>();
    worst = std::isfinite(worst) ? std::max(worst, std::sqrt(frobenius)) : std::sqrt(frobenius);
  }
  return worst;
}

void write_atomically(const std::string& path, const std::string& content) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << content;
    if (!out)
      throw study::StorageFailure("cannot write " + temporary + ": " + std::strerror(errno));
  }
  std::filesystem::rename(temporary, path);
}

/// An empty JSON object, the stand-in for an input the reproduction lacks.
const OrderedJson& none() {
  static const OrderedJson kNone = OrderedJson::object();
  return kNone;
}

/// `j[key]`, or an empty object when `j` is not an object or lacks `key`.
const OrderedJson& member(const OrderedJson& j, const char* key) {
  return j.is_object() && j.contains(key) ? j[key] : none();
}

/// Gap 8: the clip.
void gap_clip(Document& doc, const OrderedJson& f) {
  doc.heading(3, "8. The printed EKF clips every state, the joint rates included, to [−π, π]");
  Table t{
      "Share of samples of trial 0 where the true state lies outside the clip box, and "
      "the largest |x|",
      {"Scenario", "x1", "x2", "x3", "x4", "max |x1|", "max |x2|", "max |x3|", "max |x4|"},
      {}};
  for (const auto& [scenario, e] : member(member(f, "clip"), "scenarios").items()) {
    std::vector<std::string> row{scenario};
    for (const auto& v : member(e, "share_outside"))
      row.push_back(fmt(100 * value_of(v), "%.1f %%"));
    for (const auto& v : member(e, "max_abs")) row.push_back(fmt(value_of(v)));
    t.rows.push_back(row);
  }
  doc.paragraph(
      "§3.5 clips x̂ to [−π, π] elementwise. On the paper's own nlpv plant the true states "
      "leave that box (the paper's Bu drives the kinematic rows too), so the clipped EKF "
      "cannot track them there, and a clipped estimate can never reach the divergence "
      "threshold: its failures hide inside the RMSE.");
  doc.table(std::move(t));
  doc.paragraph(
      "What the suite did: the paper-faithful EKF keeps the clip (as printed); the study's "
      "EKF and UKF clip nothing. Wrapping angles to (−π, π] is a separate option, off by "
      "default.");
}

/// Gap 9: the covariance step.
void gap_covariance_step(Document& doc, const OrderedJson& f) {
  doc.heading(3, "9. The Euler covariance step P + Δt(FP + PFᵀ + Q) is not positive semidefinite");
  const OrderedJson& c = member(f, "covariance_step");
  Table t{"EKF on angles-only measurement with Q_d = " + fmt(value_of(member(c, "q_d"))) +
              " and R = " + fmt(value_of(member(c, "r"))) +
              " (the true noise), no clip; nlpv paper-1",
          {"Covariance step", "Trials", "Diverged", "Median divergence time (s)"},
          {}};
  for (const char* variant : {"paper", "discrete"}) {
    const OrderedJson& e = member(c, variant);
    t.rows.push_back({std::string(variant) == "paper" ? "Euler (as printed)"
                                                      : "discrete ΦPΦᵀ + Q_d, Joseph update",
                      fmt(value_of(member(e, "trials"))), fmt(value_of(member(e, "diverged"))),
                      fmt(value_of(member(e, "median_divergence_time")))});
  }
  doc.paragraph(
      "The Euler step adds Δt(FP + PFᵀ), which is not a congruence: with a small Q and only "
      "the angles measured, P⁻ turns indefinite within a few steps, S = CP⁻Cᵀ + R loses its "
      "definiteness and the gain explodes. The discrete step ΦPΦᵀ + Q_d (Φ = I + ΔtF, the "
      "Jacobian of the Euler map) and the Joseph update keep P positive semidefinite (a "
      "property test checks 10⁴ random steps).");
  doc.table(std::move(t));
}

/// Gap 10: Q.
void gap_process_noise(Document& doc, const OrderedJson& f, const ReproducedSettings& rigorous) {
  doc.heading(3, "10. Q = 0.005·I is neither the true noise nor a tuned model-error allowance");
  doc.paragraph(
      "Per step, the paper's Q adds Q_d = Δt·q = " + fmt(value_of(member(f, "paper_q_d"))) +
      " to each variance; the true process noise (ω held over a sample) gives "
      "Q_d = (Δt σ_ω)² = " +
      fmt(value_of(member(f, "matched_q_d"))) +
      ". Neither is a considered choice: the nominal model's error along the true "
      "trajectories is far larger than ω, so the rigorous settings tune Q_d on calibration "
      "trials disjoint from the campaign's (the same rule can tune the H∞ design).");
  Table t{"The rigorous EKF's tuned Q_d (smallest calibration criterion)",
          {"Case", "Chosen Q_d", "Criterion at the chosen Q_d"},
          {}};
  for (const auto& record : rigorous.calibration)
    if (record.is_object() && record.contains("ekf"))
      t.rows.push_back(
          {record.value("plant", "") + " " + record.value("scenario", ""),
           fmt(value_of(member(member(member(record, "ekf"), "chosen"), "q_d"))),
           fmt(value_of(member(member(member(record, "ekf"), "chosen"), "criterion")))});
  if (!t.rows.empty()) doc.table(std::move(t));
}

/// The verdict of gap 11 in words: per settings and estimator, the range over the scenarios
/// and states of the share of trials that x̂ = y wins.
std::vector<std::string> direct_baseline_verdicts(const ReproductionInput& in) {
  std::vector<std::string> verdicts;
  for (const ReproducedSettings* settings : {&in.faithful, &in.rigorous})
    for (EstimatorId estimator : {EstimatorId::Hinf, EstimatorId::Ekf}) {
      double low = INFINITY, high = -INFINITY;
      for (const char* scenario : {"paper-1", "paper-2"})
        for (int state = 1; state <= 4; ++state)
          if (const vocabulary::PairedCell* p = settings->summary.pair(
                  {"nlpv", scenario}, estimator, EstimatorId::Direct, state, MetricId::Rmse)) {
            low = std::min(low, 1 - p->comparison.win_rate);
            high = std::max(high, 1 - p->comparison.win_rate);
          }
      if (low <= high)
        verdicts.push_back(settings->label + ", " + info(estimator).label + ": x̂ = y wins " +
                           (low == high
                                ? fmt(100 * low, "%.0f %%")
                                : fmt(100 * low, "%.0f") + "–" + fmt(100 * high, "%.0f %%")) +
                           " of the trials");
    }
  return verdicts;
}

/// Gap 11: the trivial baseline.
void gap_direct_baseline(Document& doc, const ReproductionInput& in) {
  doc.heading(3, "11. The paper compares no baseline: with C = I, x̂ = y is the one to beat");
  Table t{
      "Mean RMSE (Monte Carlo) of H∞, the EKF and x̂ = y, and the share of trials in which "
      "x̂ = y has the smaller RMSE",
      {"Settings", "Scenario", "State", "H∞", "EKF", "x̂ = y", "x̂ = y beats H∞", "x̂ = y beats EKF"},
      {}};
  const std::vector<std::string> verdicts = direct_baseline_verdicts(in);
  for (const ReproducedSettings* settings : {&in.faithful, &in.rigorous})
    for (const char* scenario : {"paper-1", "paper-2"})
      for (int state = 1; state <= 4; ++state) {
        auto share = [&](EstimatorId estimator) {
          const vocabulary::PairedCell* p = settings->summary.pair(
              {"nlpv", scenario}, estimator, EstimatorId::Direct, state, MetricId::Rmse);
          return p ? fmt(100 * (1 - p->comparison.win_rate), "%.0f %%") : std::string("n/a");
        };
        auto mean = [&](EstimatorId estimator) {
          return fmt(
              mean_of(find_group(settings->summary, scenario, estimator, state, MetricId::Rmse)));
        };
        t.rows.push_back({settings->label, scenario, "x" + std::to_string(state),
                          mean(EstimatorId::Hinf), mean(EstimatorId::Ekf),
                          mean(EstimatorId::Direct), share(EstimatorId::Hinf),
                          share(EstimatorId::Ekf)});
      }
  doc.paragraph(
      "Every state is measured with noise σ_v = 3·10⁻³, so x̂ = y has RMSE ≈ σ_v after the "
      "first sample (the full-horizon RMSE includes x̂₀ − x₀ = 1 at t = 0 for every "
      "estimator alike) and an L2 gain from v to e of exactly 1 — below the certified γ of "
      "the rigorous design (" +
      fmt(value_of(member(in.rigorous.design, "gamma"))) +
      "). The paper's comparison lacks this baseline; with C = I estimation pays off only "
      "if it filters the noise better than that, and angles-only measurement (C picks θ1, "
      "θ2) is where estimation matters.");
  if (!verdicts.empty()) doc.bullets(verdicts);
  doc.table(std::move(t));
}

/// Gap 12: information pattern.
void gap_information_pattern(Document& doc) {
  doc.heading(3, "12. The paper's two estimators do not see the same measurements");
  doc.paragraph(
      "The paper's H∞ observer is a predictor (x̂ₖ₊₁ from yₖ) while its EKF corrects x̂ₖ₊₁ "
      "with yₖ₊₁: the EKF has one more sample. In hinfmc every estimator's x̂ₖ uses "
      "y₀…yₖ (the H∞ observer in its current-observer form: an Euler prediction corrected "
      "with ΔtL(ρ) and the newest measurement), and a test fails if any estimator reads a "
      "later measurement than the others.");
}

/// Gaps 8–12: what made the first release's verdict "H∞ beats the EKF in every trial" an
/// artefact of the set-up (DESIGN.md §11), with this reproduction's evidence.
void fairness_gaps(Document& doc, const ReproductionInput& in) {
  const OrderedJson& f = in.fairness.is_object() ? in.fairness : none();
  gap_clip(doc, f);
  gap_covariance_step(doc, f);
  gap_process_noise(doc, f, in.rigorous);
  gap_direct_baseline(doc, in);
  gap_information_pattern(doc);
}

/// The introduction: seed, trials, wall time and how to read the tables.
void introduction(Document& doc, const ReproductionInput& in, const OrderedJson& paper) {
  doc.heading(1, "Reproduction of the paper's Tables 1 and 2");
  doc.paragraph(
      "Seed " + std::to_string(in.seed) + ", " + std::to_string(in.trials) +
      " Monte Carlo trials per scenario on the nlpv plant (the paper's simulation model), " +
      fmt(in.seconds, "%.1f") +
      " s wall time. Paper values: " + paper["source"].get<std::string>() +
      ". \"Seeded run\" is trial 0 of the campaign; "
      "\"inside\" says whether the paper's value lies in our 95 % confidence interval "
      "of the Monte Carlo mean.");
}

/// One settings' section: its design and, per paper table, the reproduction table.
void settings_section(Document& doc, const ReproducedSettings& settings, const OrderedJson& paper) {
  doc.heading(2, "Settings: " + settings.label);
  doc.paragraph(settings.description + " Campaign database and report: " + settings.campaign_dir +
                "/.");
  doc.paragraph(
      "Certified design: formulation " + settings.design.value("formulation", "") + ", objective " +
      settings.design.value("objective", "") + ", γ = " + fmt(value_of(settings.design["gamma"])) +
      ", max ‖Lᵢ‖_F = " + fmt(max_gain_norm(settings.design)) + ", certificate feasible: " +
      (settings.design["certificate"].value("feasible", false) ? "yes" : "no") +
      ". The paper reports γ∞ = " +
      fmt(paper["constants"]["gamma_inf"]["value"].get<double>(), "%.5g") + ".");
  for (const auto& table : paper["tables"]) {
    doc.heading(3, "Table " + table["table"].dump() + " (" + table["scenario"].get<std::string>() +
                       "), " + settings.label);
    reproduction_table(doc, table, settings);
    int total = 0;
    const int inside = count_inside(table, settings, total);
    doc.paragraph(std::to_string(inside) + " of " + std::to_string(total) +
                  " paper values lie inside our 95 % CI.");
  }
}

/// Gap 1: vertices.
void gap_vertices(Document& doc, const ReproductionInput& in) {
  doc.heading(3, "1. A₁, A₂ (and L₁, L₂) are not printed");
  doc.paragraph(
      "The paper gives only γ∞ = 0.22512, L_f ≈ 1.289 and L_φ ≈ 0.09. hinfmc builds "
      "the vertices itself by linearizing the Simbody arm at rest under the "
      "gravity-compensating torque at documented operating points:");
  for (const auto& v : in.vertices)
    doc.preformatted("q = (" + fmt(value_of(v["q"][0])) + ", " + fmt(value_of(v["q"][1])) +
                     ") rad\nA =\n" + matrix_text(v["A"]));
}

/// Gap 2: unbounded LMI.
void gap_unbounded_lmi(Document& doc, const ReproductionInput& in) {
  doc.heading(3,
              "2. LMI (21) is unbounded as stated with C = I; the noise channel bypasses the gain");
  const OrderedJson& lmi = in.unnormalized_paper_lmi;
  doc.paragraph("Solver status of LMI (21) as printed (C = I, no normalization, no disk): " +
                lmi["solver"].value("status", "") +
                ". Reason: " + lmi["solver"].value("reason", ""));
  if (lmi.contains("unboundedness") && lmi["unboundedness"].is_object()) {
    Table t{"", {"γ (certified feasible point)", "max ‖Lᵢ‖₂", "largest LMI eigenvalue"}, {}};
    const auto& u = lmi["unboundedness"];
    for (std::size_t i = 0; i < u["gamma"].size(); ++i)
      t.rows.push_back({fmt(value_of(u["gamma"][i])), fmt(value_of(u["max_gain_norm"][i])),
                        fmt(value_of(u["max_eigenvalue"][i]))});
    doc.table(std::move(t));
  }
  Table t{"", {"κ", "γ", "max ‖Lᵢ‖_F"}, {}};
  for (const auto& k : in.kappa_sweep)
    t.rows.push_back(
        {fmt(value_of(k["kappa"])), fmt(value_of(k["gamma"])), fmt(value_of(k["max_gain_norm"]))});
  doc.paragraph(
      "With the normalization P ⪰ I and the gain bound ‖Yᵢ‖₂ ≤ κ (no disk) the "
      "problem is bounded and γ depends on κ — so the paper's γ∞ depends on a "
      "normalization it does not state:");
  doc.table(std::move(t));
  doc.paragraph("What the suite did:");
  doc.bullets({"it refuses to \"solve\" LMI (21) unnormalized;",
               "the paper-faithful settings add P ⪰ I and the disk region (so the "
               "Euler-sampled observer is stable);",
               "the rigorous settings use the bounded-real LMI, in which measurement noise "
               "enters through the gain (the Yᵢ column)."});
}

/// Gap 3: EKF as printed.
void gap_ekf_as_printed(Document& doc, const ReproductionInput& in) {
  doc.heading(3, "3. The EKF Jacobian uses 0.1·cos while Φ = 0.5·sin; eq. (31) has no Bu");
  Table t{"", {"Scenario", "State", "EKF as printed", "discrete EKF, tuned Q"}, {}};
  for (const char* scenario : {"paper-1", "paper-2"})
    for (int state = 1; state <= 4; ++state) {
      t.rows.push_back({scenario, "x" + std::to_string(state),
                        fmt(mean_of(find_group(in.faithful.summary, scenario, EstimatorId::Ekf,
                                               state, MetricId::Rmse))),
                        fmt(mean_of(find_group(in.rigorous.summary, scenario, EstimatorId::Ekf,
                                               state, MetricId::Rmse)))});
    }
  doc.paragraph(
      "The paper-faithful EKF implements eqs. (31)–(34) exactly as printed (a unit "
      "test pins the Jacobian and the missing Bu); the rigorous settings use the "
      "discrete EKF (exact Jacobian, Bu in the prediction; see items 8–10). Mean EKF RMSE:");
  doc.table(std::move(t));
}

/// Gap 4: identical EKF columns.
void gap_identical_ekf_columns(Document& doc, const ReproductionInput& in,
                               const OrderedJson& paper) {
  doc.heading(3, "4. The EKF RMSE columns of Tables 1 and 2 are identical");
  const auto& t1 = paper["tables"][0]["rows"];
  const auto& t2 = paper["tables"][1]["rows"];
  int identical = 0;
  Table t{"", {"State", "paper Table 1", "paper Table 2", "ours, paper-1", "ours, paper-2"}, {}};
  for (std::size_t i = 0; i < t1.size(); ++i) {
    const int state = static_cast<int>(i + 1);
    const double ekf_1 = paper_value(t1[i], MetricId::Rmse, 1);
    const double ekf_2 = paper_value(t2[i], MetricId::Rmse, 1);
    identical += ekf_1 == ekf_2;
    t.rows.push_back({"x" + std::to_string(state), fmt(ekf_1), fmt(ekf_2),
                      fmt(mean_of(find_group(in.faithful.summary, "paper-1", EstimatorId::Ekf,
                                             state, MetricId::Rmse))),
                      fmt(mean_of(find_group(in.faithful.summary, "paper-2", EstimatorId::Ekf,
                                             state, MetricId::Rmse)))});
  }
  doc.paragraph(std::to_string(identical) +
                " of 4 EKF RMSE values are identical between the "
                "paper's two tables although B and u differ; in our paper-faithful Monte Carlo "
                "they differ:");
  doc.table(std::move(t));
}

/// Gap 5: NRMSE vs RMSE.
void gap_nrmse_vs_rmse(Document& doc, const OrderedJson& paper) {
  doc.heading(3, "5. NRMSE and RMSE disagree within one state");
  Table t{"", {"Table", "State", "implied range from H∞", "implied range from EKF", "ratio"}, {}};
  for (const auto& table : paper["tables"])
    for (const auto& row : table["rows"]) {
      const double range_h =
          paper_value(row, MetricId::Rmse, 0) / paper_value(row, MetricId::Nrmse, 0) * 100;
      const double range_e =
          paper_value(row, MetricId::Rmse, 1) / paper_value(row, MetricId::Nrmse, 1) * 100;
      t.rows.push_back({"Table " + table["table"].dump(), "x" + row["state"].dump(), fmt(range_h),
                        fmt(range_e),
                        fmt(std::max(range_h, range_e) / std::min(range_h, range_e), "%.3g")});
    }
  doc.paragraph(
      "NRMSE = RMSE / (max x − min x) uses the true state's range, the same for both "
      "estimators, so RMSE/NRMSE must agree between the H∞ and EKF columns. The "
      "ranges implied by the paper's numbers (e.g. Table 1, x₂: H∞ 0.0581 → 2.15 %, "
      "EKF 0.1457 → 1.54 %):");
  doc.table(std::move(t));
  doc.paragraph(
      "hinfmc computes NRMSE from the same true trajectory for both estimators, so "
      "its implied ranges agree exactly (tested against the series in tests/study).");
}

/// Gap 6: eq. (24).
void gap_phi_kinematic_rows(Document& doc, const ReproductionInput& in) {
  doc.heading(3, "6. Eq. (24) puts θ̇ in Φ's kinematic rows, which A already contains");
  doc.paragraph(
      "The arm's linearization has the kinematic rows [0 1 0 0] and [0 0 0 1] "
      "(see item 1), so eq. (24) would count θ̇ twice. The suite follows the paper's "
      "simulation (§3.5, Φ = 0.5·sin(x)) and offers a structured Φ = Gφ acting on the "
      "acceleration rows only ([synthesis] structured = true). Lipschitz estimates "
      "(eq. (26) / Jacobian norm): Φ = 0.5 sin(x): " +
      fmt(value_of(in.lipschitz["phi"]["pairwise_eq26"])) + " / " +
      fmt(value_of(in.lipschitz["phi"]["jacobian_norm"])) +
      " (exact 0.5); the arm's own remainder f(x) − A₁x: " +
      fmt(value_of(in.lipschitz["arm_remainder"]["pairwise_eq26"])) + " / " +
      fmt(value_of(in.lipschitz["arm_remainder"]["jacobian_norm"])) +
      " over its documented domain, against the paper's 1.289 (domain not given). "
      "L_φ by eq. (29) as printed: " +
      fmt(value_of(in.lipschitz["L_phi"]["eq29_as_printed"])) +
      "; the spectral bound max ‖A(payload) − A(nominal)‖₂ over payloads: " +
      fmt(value_of(in.lipschitz["L_phi"]["spectral_payload"])) +
      ", against the paper's 0.09 (eq. (29) divides a matrix norm by a state norm).");
}

/// Gap 7: algebra.
void gap_algebra(Document& doc, const ReproductionInput& in) {
  doc.heading(3, "7. Algebra slips in eqs. (15)–(16)");
  doc.paragraph(
      "The completion of squares in eqs. (15)–(16) mixes terms (v(t)ᵀω(t), "
      "2eᵀPᵀPe) and does not lead to (18) as printed. The rigorous settings use the "
      "bounded-real derivation of DESIGN.md §2b (S-procedure for the Lipschitz term, "
      "ω + ΔA·x and v as disturbances); its certificate: feasible = " +
      std::string(in.rigorous.design["certificate"].value("feasible", false) ? "yes" : "no") +
      ", γ = " + fmt(value_of(in.rigorous.design["gamma"])) +
      "; the empirical L2 gain never exceeds γ in the tests (tests/model/trial_test.cpp).");
}

/// Gaps 1–7: the paper's own gaps and inconsistencies, and what the suite did.
void paper_gaps(Document& doc, const ReproductionInput& in, const OrderedJson& paper) {
  doc.heading(2, "The paper's gaps and inconsistencies, and what the suite did");
  gap_vertices(doc, in);
  gap_unbounded_lmi(doc, in);
  gap_ekf_as_printed(doc, in);
  gap_identical_ekf_columns(doc, in, paper);
  gap_nrmse_vs_rmse(doc, paper);
  gap_phi_kinematic_rows(doc, in);
  gap_algebra(doc, in);
}

}  // namespace

const OrderedJson& paper_values() {
  static const OrderedJson values = OrderedJson::parse(kPaperTablesJson);
  return values;
}

void write_reproduction(const ReproductionInput& in, const std::string& dir) {
  const OrderedJson& paper = paper_values();
  Document doc;
  introduction(doc, in, paper);
  for (const ReproducedSettings* settings : {&in.faithful, &in.rigorous})
    settings_section(doc, *settings, paper);
  paper_gaps(doc, in, paper);
  fairness_gaps(doc, in);

  std::filesystem::create_directories(dir);
  write_atomically(dir + "/reproduction.md", doc.markdown());
  write_atomically(dir + "/reproduction.html", doc.html("hinfmc — reproduction of the paper"));
}

}  // namespace hinfmc::reports
