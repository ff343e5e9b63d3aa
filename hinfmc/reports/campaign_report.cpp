#include "hinfmc/reports/campaign_report.hpp"

#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <utility>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/reports/document.hpp"
#include "hinfmc/reports/findings.hpp"
#include "hinfmc/reports/report_figures.hpp"
#include "hinfmc/reports/report_tables.hpp"

namespace hinfmc::reports {

namespace {

using detail::Case;
using detail::FigureFile;
using detail::significant;
using vocabulary::info;

const OrderedJson& member(const OrderedJson& object, const char* key) {
  static const OrderedJson kNull;
  if (!object.is_object()) return kNull;
  const auto it = object.find(key);
  return it == object.end() ? kNull : *it;
}

std::string text_or(const OrderedJson& value, const std::string& fallback) {
  return value.is_null() ? fallback : detail::json_text(value);
}

std::string case_title(const Case& c) {
  return c.plant + " plant, scenario " + c.scenario + ", " + c.measurement + " measurement";
}

std::string mean_ci(double mean, double ci95) {
  if (std::isnan(mean)) return "n/a";
  return significant(mean) + " ± " + (std::isnan(ci95) ? std::string("n/a") : significant(ci95));
}

std::string median_range(const vocabulary::GroupCell* g) {
  if (!g) return "n/a";
  // With censored trials ("never") the median counts them, ranked last.
  if (g->infinite > 0)
    return std::isinf(g->survival_median) ? "never (median)"
                                          : significant(g->survival_median) + " (with never)";
  if (std::isnan(g->stats.median)) return "n/a";
  return significant(g->stats.median) + " [" + significant(g->stats.p05) + ", " +
         significant(g->stats.p95) + "]";
}

/// "lower RMSE, lower NRMSE (%), higher R²": what "better" means for each metric.
std::string better_directions() {
  std::string text;
  for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
    text += std::string(text.empty() ? "" : ", ") +
            (m.better == statistics::Better::Lower ? "lower " : "higher ") + m.label;
  return text;
}

std::string estimator_list(const std::vector<vocabulary::EstimatorId>& estimators) {
  std::string text;
  for (vocabulary::EstimatorId e : estimators)
    text += (text.empty() ? "" : ", ") + std::string(info(e).label);
  return text.empty() ? "none" : text;
}

/// Flattens the configuration into dotted keys; arrays and empty objects stay one value.
void flatten(const OrderedJson& value, const std::string& prefix,
             std::vector<std::vector<std::string>>& rows) {
  if (value.is_object() && !value.empty()) {
    for (const auto& [key, child] : value.items())
      flatten(child, prefix.empty() ? key : prefix + "." + key, rows);
    return;
  }
  rows.push_back({prefix, detail::json_text(value)});
}

void settings_section(Document& doc, const vocabulary::CampaignSummary& summary) {
  const vocabulary::CampaignInfo& campaign = summary.campaign;
  doc.heading(2, "Appendix: campaign settings", "settings");
  Table t{"", {"Setting", "Value"}, {}};
  t.rows = {{"Name", campaign.name},
            {"Seed", std::to_string(campaign.seed)},
            {"Trials stored / total",
             std::to_string(campaign.trials_stored) + " / " + std::to_string(campaign.trials)},
            {"Shard (index/count)",
             std::to_string(campaign.shard_index) + "/" + std::to_string(campaign.shard_count)},
            {"Trial range", "[" + std::to_string(campaign.first_trial) + ", " +
                                std::to_string(campaign.end_trial) + ")"},
            {"Estimators", estimator_list(campaign.estimators)},
            {"Version", campaign.version},
            {"Started", campaign.started_at},
            {"Finished", campaign.finished_at.empty() ? "not finished" : campaign.finished_at},
            {"Configuration source", campaign.config_source}};
  doc.table(std::move(t));

  doc.heading(3, "Effective configuration");
  Table config{"", {"Setting", "Value"}, {}};
  flatten(campaign.config, "", config.rows);
  doc.table(std::move(config));
}

Table matrix_table(const std::string& caption, const OrderedJson& matrix) {
  Table t{caption, {""}, {}};
  std::size_t columns = 0;
  for (const auto& row : matrix) columns = std::max(columns, row.is_array() ? row.size() : 0);
  for (std::size_t j = 0; j < columns; ++j) t.header.push_back("col " + std::to_string(j + 1));
  std::size_t i = 0;
  for (const auto& row : matrix) {
    std::vector<std::string> cells{"row " + std::to_string(++i)};
    for (std::size_t j = 0; j < columns; ++j)
      cells.push_back(row.is_array() && j < row.size() && row[j].is_number()
                          ? significant(row[j].get<double>())
                          : "n/a");
    t.rows.push_back(std::move(cells));
  }
  return t;
}

std::string design_number(const OrderedJson& value, int digits = 4) {
  return value.is_number() ? significant(value.get<double>(), digits) : text_or(value, "n/a");
}

/// "q_d = 1e-06", "disk_radius = 0.7, alpha = 1, noise_weight = 10, gamma = 1.2".
std::string candidate_settings(const OrderedJson& entry) {
  std::string text;
  for (const auto& [key, value] : entry.items()) {
    if (key == "criterion" || key == "diverged" || key == "certified" || key == "reason") continue;
    text += (text.empty() ? "" : ", ") + key + " = " + design_number(value);
  }
  return text;
}

void design_section(Document& doc, const ReportInput& input) {
  doc.heading(2, "Certified design", "design");
  const OrderedJson stored = input.design.is_array()    ? input.design
                             : input.design.is_object() ? OrderedJson::array({input.design})
                                                        : OrderedJson::array();
  OrderedJson designs = OrderedJson::array();
  for (const auto& d : stored)
    if (!d.contains("calibration") && !d.contains("coverage") && !d.contains("infeasible"))
      designs.push_back(d);
  if (designs.empty()) {
    doc.paragraph(
        "No synthesis result is stored with this campaign; the summary lists the designs "
        "below.");
    Table t{"", {"Φ gain", "Formulation", "γ", "Certified"}, {}};
    for (const vocabulary::DesignInfo& d : input.summary.design)
      t.rows.push_back({significant(d.phi_gain), d.formulation, significant(d.gamma, 6),
                        d.certified ? "true" : "false"});
    if (t.rows.empty())
      doc.paragraph(
          "The summary lists no design either: no LMI was solved for this campaign (its "
          "estimators do not include the H∞ observer, or the design was not stored).");
    else
      doc.table(std::move(t));
    return;
  }

  Table overview{"",
                 {"Case", "Tuning", "Φ gain", "Formulation", "γ", "Certified", "Feasible",
                  "min eig P", "Current-form bound", "Solver status", "Iterations", "Seconds"},
                 {}};
  for (const auto& d : designs) {
    const OrderedJson& certificate = member(d, "certificate");
    const OrderedJson& solver = member(d, "solver");
    const bool calibrated = d.contains("scenario");
    const std::string point =
        d.contains("sweep_point") ? "point " + text_or(member(d, "sweep_point"), "") + ": " : "";
    overview.rows.push_back(
        {point + (calibrated
                      ? text_or(member(d, "plant"), "") + " " + text_or(member(d, "scenario"), "")
                      : "every case"),
         calibrated ? "calibrated: " + candidate_settings(member(d, "tuning")) : "fixed",
         design_number(member(d, "phi_gain")), text_or(member(d, "formulation"), "n/a"),
         design_number(member(d, "gamma"), 6), text_or(member(d, "certified"), "n/a"),
         text_or(member(certificate, "feasible"), "n/a"),
         design_number(member(certificate, "min_eigenvalue_P")),
         design_number(member(d, "current_form_bound")), text_or(member(solver, "status"), "n/a"),
         text_or(member(solver, "iterations"), "n/a"), design_number(member(solver, "seconds"))});
  }
  doc.table(std::move(overview));
  if (input.summary.sweep.active()) {
    doc.paragraph(
        "The gains and certificates of every point are stored with the campaign (results.sqlite, "
        "campaign.design_json).");
    return;
  }

  for (const auto& d : designs) {
    const OrderedJson& certificate = member(d, "certificate");
    const OrderedJson& solver = member(d, "solver");
    const std::string which = d.contains("scenario")
                                  ? text_or(member(d, "plant"), "") + " " +
                                        text_or(member(d, "scenario"), "") + " (calibrated), "
                                  : "";
    doc.heading(3, which + "Φ gain " + design_number(member(d, "phi_gain")) + ": " +
                       text_or(member(d, "formulation"), "n/a") +
                       ", γ = " + design_number(member(d, "gamma"), 6));
    doc.paragraph("Solver: status " + text_or(member(solver, "status"), "n/a") + " (" +
                  text_or(member(solver, "reason"), "no reason given") + "), " +
                  text_or(member(solver, "iterations"), "n/a") + " iterations (" +
                  text_or(member(solver, "phase1_iterations"), "n/a") + " in phase 1), " +
                  design_number(member(solver, "seconds")) + " s. Certificate: feasible " +
                  text_or(member(certificate, "feasible"), "n/a") + ", min eigenvalue of P " +
                  design_number(member(certificate, "min_eigenvalue_P")) + ", required margin " +
                  design_number(member(certificate, "required_margin")) +
                  " (met: " + text_or(member(certificate, "meets_required_margin"), "n/a") +
                  "). L_f = " + design_number(member(d, "L_f")) +
                  ", L_φ = " + design_number(member(d, "L_phi")) + ".");
    const OrderedJson& bound = member(d, "current_form_bound");
    if (bound.is_number())
      doc.paragraph(
          "The observer runs in its current-observer form, whose error is e⁺ = M(ρ)e + "
          "ΔtG(ρ)δ + noise with M(ρ) = (I − ΔtL(ρ)C)(I + ΔtA(ρ)), G(ρ) = I − ΔtL(ρ)C and "
          "‖δ‖ ≤ L_f‖e‖; its contraction factor is at most " +
          design_number(bound) + " for every ρ, in the norm of " +
          text_or(member(d, "current_form_norm"), "n/a") + " (" +
          (bound.get<double>() < 1 ? "< 1: certified contracting, for arbitrarily fast ρ(t)"
                                   : "≥ 1: NOT certified contracting by this bound") +
          ").");

    Table blocks{"Certificate: largest eigenvalue of each LMI block (negative = holds)",
                 {"Block", "Size", "Max eigenvalue", "Holds"},
                 {}};
    const OrderedJson& block_list = member(certificate, "blocks");
    if (block_list.is_array() && !block_list.empty()) {
      for (const auto& b : block_list)
        blocks.rows.push_back({text_or(member(b, "name"), "n/a"), text_or(member(b, "size"), "n/a"),
                               design_number(member(b, "max_eigenvalue")),
                               text_or(member(b, "holds"), "n/a")});
    } else {
      std::size_t i = 0;
      for (const auto& value : member(certificate, "max_eigenvalues"))
        blocks.rows.push_back({"block " + std::to_string(++i), "n/a", design_number(value), "n/a"});
    }
    if (!blocks.rows.empty()) doc.table(std::move(blocks));

    const OrderedJson& gains = member(d, "L");
    if (gains.is_array() && !gains.empty()) {
      std::size_t i = 0;
      for (const auto& L : gains) {
        ++i;
        doc.table(matrix_table(
            "Observer gain L_" + std::to_string(i) + " (vertex " + std::to_string(i) + ")", L));
      }
    } else {
      doc.paragraph("No observer gains are stored (the design is not certified).");
    }
    if (member(d, "P").is_array()) doc.table(matrix_table("Lyapunov matrix P", member(d, "P")));
  }
}

/// What the calibration trials were drawn under (a record's "conditions").
std::string tuning_conditions_text(const OrderedJson& conditions) {
  if (conditions.is_object()) {
    const std::string payload =
        member(conditions, "payload") == "fixed"
            ? "a fixed payload of " + design_number(member(conditions, "payload_mean")) + " kg"
            : text_or(member(conditions, "payload"), "") + " payloads in [" +
                  design_number(member(conditions, "payload_min")) + ", " +
                  design_number(member(conditions, "payload_max")) + "] kg";
    return "Tuned here, tested there: the calibration trials were drawn under declared "
           "conditions — " +
           payload + ", ‖ΔA‖₂ ≤ " + design_number(member(conditions, "delta_a_bound")) + ", " +
           (member(conditions, "noise") == "gaussian" ? "Gaussian noise"
                                                      : "the trials' noise classes") +
           " (conditions) — and the campaign's trials under [uncertainty].";
  }
  if (conditions == "nominal")
    return "Tuned here, tested there: the calibration trials were drawn under the nominal "
           "model the estimators carry (the arm's own payload, no ΔA, no link perturbation, "
           "Gaussian noise), the campaign's trials under [uncertainty] ("
           "conditions = \"nominal\"): every number below measures robustness to the model "
           "error between the two.";
  return "The calibration trials were drawn under the test conditions ([uncertainty] and "
         "[noise], conditions = \"test\"): each estimator is tuned where it is "
         "tested, so the campaign measures accuracy, not robustness to a wrong model.";
}

void calibration_section(Document& doc, const ReportInput& input) {
  std::vector<OrderedJson> records;
  std::vector<std::string> points;  // "point k: " in a sweep, else empty
  if (input.design.is_array())
    for (const auto& d : input.design)
      if (d.contains("calibration")) {
        records.push_back(d["calibration"]);
        points.push_back(d.contains("sweep_point")
                             ? "point " + text_or(member(d, "sweep_point"), "") + ": "
                             : "");
      }
  if (records.empty()) return;
  doc.heading(2, "Calibration", "calibration");
  const OrderedJson& first = records.front();
  doc.paragraph("Tuned noise models and the calibrated H∞ design were chosen by one rule on " +
                text_or(member(first, "trials"), "n/a") +
                " calibration trials per case, whose trial indices start at " +
                text_or(member(first, "first_trial_index"), "n/a") +
                " (disjoint from the campaign's): the candidate with the smallest mean over the "
                "trials of Σ_j w_j mean_{t ≥ " +
                design_number(member(first, "from")) + " s} (x_j − x̂_j)², w = (" +
                [&] {
                  std::string w;
                  for (const auto& v : member(first, "weights"))
                    w += (w.empty() ? "" : ", ") + design_number(v);
                  return w.empty() ? std::string("1, 1, 1, 1") : w;
                }() +
                ") (the " + text_or(member(first, "criterion"), "sum") +
                " criterion); a candidate that diverged in any calibration trial was out, and "
                "criteria within 0.1 % tie (the first tried wins). Past the initial grid each "
                "parameter was searched on its lattice until the choice was a lattice minimum or "
                "at a hard limit; the counts below give each estimator's evaluations.");
  // The tuning conditions, once for all cases or per group of cases that share them (a
  // scenario may declare its own: the study's mistuning axis).
  std::vector<OrderedJson> conditions;             // distinct, in order of first appearance
  std::vector<std::vector<std::string>> cases_of;  // the cases of each
  for (std::size_t r = 0; r < records.size(); ++r) {
    const OrderedJson& c = member(records[r], "conditions");
    std::size_t k = 0;
    while (k < conditions.size() && conditions[k] != c) ++k;
    if (k == conditions.size()) {
      conditions.push_back(c);
      cases_of.emplace_back();
    }
    cases_of[k].push_back(points[r] + text_or(member(records[r], "plant"), "") + " " +
                          text_or(member(records[r], "scenario"), "") + " " +
                          text_or(member(records[r], "measurement"), ""));
  }
  for (std::size_t k = 0; k < conditions.size(); ++k) {
    std::string which;
    if (conditions.size() > 1)
      for (const std::string& label : cases_of[k])
        which += (which.empty() ? " Cases: " : ", ") + label;
    doc.paragraph(tuning_conditions_text(conditions[k]) + (which.empty() ? "" : which + "."));
  }
  for (std::size_t r = 0; r < records.size(); ++r)
    for (const vocabulary::EstimatorInfo& e : vocabulary::kEstimators) {
      const OrderedJson& record = records[r];
      const OrderedJson& choice = member(record, e.name);
      if (!choice.is_object()) continue;
      std::string caveat = member(choice, "current_form_fallback") == true
                               ? " — no candidate has a current-form bound < 1; chosen among "
                                 "the LMI-certified"
                               : "";
      // Still on an edge after the grid extended: only a hard limit (or the step limit) stops.
      for (const auto& edge : member(choice, "grid_edges"))
        caveat += " — on the " + text_or(member(edge, "side"), "") +
                  " edge of what was tried: " + text_or(member(edge, "axis"), "") + " = " +
                  design_number(member(edge, "value")) + " (" + text_or(member(edge, "why"), "") +
                  ")";
      if (member(choice, "grid_candidates").is_number())
        caveat += "; " + text_or(member(choice, "grid_candidates"), "0") +
                  " candidates of the grid, " +
                  text_or(member(choice, "extended_candidates"), "0") + " beyond them" +
                  (member(record, "search_rounds").is_number()
                       ? " in " + text_or(member(record, "search_rounds"), "0") + " rounds"
                       : std::string());
      Table t{points[r] + text_or(member(record, "plant"), "") + " " +
                  text_or(member(record, "scenario"), "") + " " +
                  text_or(member(record, "measurement"), "") + ", " + e.label + ": chosen " +
                  candidate_settings(member(choice, "chosen")) + caveat,
              {"Candidate", "Criterion", "Outcome"},
              {}};
      for (const auto& c : member(choice, "candidates"))
        t.rows.push_back({candidate_settings(c), design_number(member(c, "criterion")),
                          member(c, "certified").is_boolean()
                              ? "not certified: " + text_or(member(c, "reason"), "")
                          : member(c, "diverged") == true ? "diverged"
                                                          : "ok"});
      doc.table(std::move(t));
    }
}

/// The first section: the summary figure of each measurement configuration, then per case
/// the ranking, the pair verdicts, the baseline check and the certificate coverage
/// (reports/findings.hpp holds the rule).
void findings_section(Document& doc, const ReportInput& input,
                      const std::vector<FigureFile>& figures) {
  const vocabulary::CampaignSummary& summary = input.summary;
  const Findings findings = find_findings(summary);
  const vocabulary::MetricInfo& metric = info(vocabulary::kHeadlineMetric);
  const OrderedJson& metrics = member(summary.campaign.config, "metrics");
  doc.heading(2, "Findings", "findings");
  if (!findings.answer.empty()) doc.paragraph("The answer. " + findings.answer);
  doc.paragraph(
      std::string("Verdicts on the ") + metric.label +
      " over [T_s, T], T_s = " + text_or(member(metrics, "steady_from"), "1 s") +
      " s (the other metrics are in the error tables), from the paired ratio first/second with "
      "its 95 % CI against the margin δ = " +
      significant(100 * summary.campaign.margin, 2) +
      " % ([metrics] margin): better when the CI lies beyond the margin, the Wilcoxon p (Holm-"
      "adjusted over the case's pairs and states) is below " +
      significant(kAlpha, 2) +
      " and most trials agree; equivalent when the CI lies inside [1/(1 + δ), 1 + δ] (TOST); "
      "inconclusive otherwise. An estimator that diverged in any trial of a case loses there "
      "on every state.");
  for (const FigureFile& f : figures)
    if (f.case_index == detail::kSummaryFigure)
      doc.figure({f.stem, f.alt, f.caption, f.width, f.height});

  std::vector<std::string> baseline_lines, coverage_lines;
  for (const CaseFindings& c : findings.cases) {
    if (findings.baseline_runs) baseline_lines.push_back(c.where.label() + ": " + c.baseline + ".");
    coverage_lines.push_back(c.where.label() + ": " + coverage_sentence(c));
    if (const std::string s = certificate_sentence(c); !s.empty())
      coverage_lines.push_back(c.where.label() + ": " + s);
  }
  if (findings.baseline_runs) {
    doc.heading(3, "Against the trivial baseline");
    doc.bullets(baseline_lines);
  } else {
    doc.paragraph(std::string("This campaign does not run the baseline ") +
                  info(vocabulary::kBaselineEstimator).name +
                  ": add it to [campaign] estimators to learn whether estimation helps at all.");
  }
  doc.heading(3, "Certificate coverage");
  std::string note;
  if (input.design.is_array())
    for (const auto& d : input.design)
      if (d.contains("coverage")) {
        const OrderedJson& cov = d["coverage"];
        note = "Coverage is judged against L_φ = " + design_number(member(cov, "L_phi")) + " (" +
               (text_or(member(cov, "formulation"), "") == "paper"
                    ? "the paper formulation: L_φ enters LMI (21)"
                    : "the bounded-real design takes ΔA·x as a disturbance, so its γ holds for "
                      "any ΔA and grows with it; L_φ does not enter its LMI, so the set is "
                      "declared, not certified") +
               ").";
        const OrderedJson& payload = member(cov, "payload_certificate");
        if (payload.is_object())
          note += std::string(" L_phi = \"payload\": the payload range [") +
                  design_number(member(payload, "payload_range")[0]) + ", " +
                  design_number(member(payload, "payload_range")[1]) +
                  "] kg needs L_φ = " + design_number(member(payload, "wanted_L_phi")) + "; " +
                  (member(payload, "feasible") == true
                       ? "certified."
                       : "NOT certifiable: the largest certifiable interval is [" +
                             design_number(member(payload, "certified_payload")[0]) + ", " +
                             design_number(member(payload, "certified_payload")[1]) +
                             "] kg (L_φ = " + design_number(member(payload, "certified_L_phi")) +
                             "), and the campaign ran with that design.");
      }
  if (!note.empty()) doc.paragraph(note);
  doc.bullets(coverage_lines);
  // The headline statistics split by coverage, where a case has trials on both sides.
  std::vector<vocabulary::Case> split_cases;
  for (const vocabulary::CoverageSplit& cell : summary.coverage_split)
    if (std::find(split_cases.begin(), split_cases.end(), cell.where) == split_cases.end())
      split_cases.push_back(cell.where);
  if (split_cases.empty())
    doc.paragraph(
        "No case has trials on both sides of the certificate, so there is no split of the "
        "statistics into covered and not covered trials: in each case every trial lies on "
        "the same side.");
  for (const vocabulary::Case& where : split_cases) {
    Table t{std::string(metric.label) + " inside and outside the certified set, " + where.label() +
                " (mean ± 95 % CI, n)",
            {"Estimator", "State", "covered", "not covered"},
            {}};
    for (const vocabulary::CoverageSplit& cell : summary.coverage_split) {
      if (!(cell.where == where)) continue;
      auto side = [](const statistics::Summary& st) {
        return mean_ci(st.mean, st.ci95) + " (" + std::to_string(st.n) + ")";
      };
      t.rows.push_back({info(cell.estimator).label, "x" + std::to_string(cell.state),
                        side(cell.covered), side(cell.not_covered)});
    }
    doc.table(std::move(t));
  }

  for (const CaseFindings& c : findings.cases) {
    doc.heading(3, "Findings: " + c.where.plant + " plant, scenario " + c.where.scenario + ", " +
                       c.where.measurement + " measurement");
    std::string text = c.best + ".";
    text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
    for (const PairVerdict& v : c.verdicts) text += " " + v.sentence;
    doc.paragraph(text);
    Table ranking{
        std::string(metric.label) + " per state, best first (mean ± 95 % CI)", {"State"}, {}};
    for (std::size_t r = 0; r < summary.campaign.estimators.size(); ++r)
      ranking.header.push_back("rank " + std::to_string(r + 1));
    for (const StateRanking& r : c.ranking) {
      std::vector<std::string> row{"x" + std::to_string(r.state)};
      for (const RankedEstimator& e : r.ranked)
        row.push_back(std::string(info(e.estimator).label) + " " + mean_ci(e.mean, e.ci95));
      ranking.rows.push_back(std::move(row));
    }
    doc.table(std::move(ranking));
    Table pairs{"Paired verdicts: ratio first/second of the " + std::string(metric.label) +
                    " [95 % CI], Holm-adjusted Wilcoxon p and the first estimator's win rate",
                {"Pair", "x1", "x2", "x3", "x4"},
                {}};
    for (const PairVerdict& v : c.verdicts) {
      std::vector<std::string> row{std::string(info(v.first).label) + " vs " +
                                   info(v.second).label};
      for (std::size_t s = 0; s < v.states.size(); ++s) {
        const std::string word =
            v.states[s] == Verdict::FirstBetter    ? std::string(info(v.first).label) + " better"
            : v.states[s] == Verdict::SecondBetter ? std::string(info(v.second).label) + " better"
            : v.states[s] == Verdict::Equivalent   ? "equivalent"
            : v.states[s] == Verdict::Inconclusive ? "inconclusive"
                                                   : "undefined";
        row.push_back(word + " (" + significant(v.ratio[s], 3) + " [" +
                      significant(v.ratio_lo[s], 3) + ", " + significant(v.ratio_hi[s], 3) +
                      "], p_Holm " + detail::p_value_text(v.holm_p[s]) + ", win " +
                      significant(v.win_rate[s], 2) + ")");
      }
      pairs.rows.push_back(std::move(row));
    }
    if (!pairs.rows.empty()) doc.table(std::move(pairs));
  }
}

/// Whether each estimator beats the trivial baseline (x̂ = y, finite-difference rates): one
/// sentence per estimator, then a table of the verdict per case and state. An estimator
/// loses on a state when it is worse by the headline metric and the paired 95 % CI of the
/// difference excludes zero; it beats the baseline in the mirror case; otherwise no verdict.
void baseline_section(Document& doc, const vocabulary::CampaignSummary& summary,
                      const std::vector<Case>& cases) {
  using vocabulary::EstimatorId;
  const EstimatorId baseline = vocabulary::kBaselineEstimator;
  const vocabulary::MetricInfo& metric = info(vocabulary::kHeadlineMetric);
  const std::vector<EstimatorId>& estimators = summary.campaign.estimators;
  doc.heading(2, "The baseline check in detail", "baseline");
  if (std::find(estimators.begin(), estimators.end(), baseline) == estimators.end()) {
    doc.paragraph(std::string("This campaign does not run the baseline ") + info(baseline).name +
                  " (" + info(baseline).description +
                  "): add it to [campaign] estimators to learn whether estimation helps at all.");
    return;
  }
  Table t{std::string(metric.label) + " ratio estimator / " + info(baseline).label +
              " [paired 95 % CI] and the verdict",
          {"Estimator", "Case", "x1", "x2", "x3", "x4"},
          {}};
  std::vector<std::string> sentences;
  for (EstimatorId estimator : estimators) {
    if (estimator == baseline) continue;
    int lost = 0, won = 0, judged = 0;
    for (const Case& c : cases) {
      std::vector<std::string> row{info(estimator).label, case_title(c)};
      // A trial in which the estimator diverged has no metric and drops out of the paired
      // comparison; a divergence is a loss to a baseline that cannot diverge on its own.
      std::int64_t diverged = 0;
      for (const vocabulary::DivergenceCount& d : summary.diverged)
        if (d.where == c.id() && d.estimator == estimator) diverged += d.trials;
      for (int state = 1; state <= 4; ++state) {
        if (diverged > 0) {
          ++judged;
          ++lost;
          row.push_back("LOSES (diverged in " + std::to_string(diverged) + " trials)");
          continue;
        }
        // Oriented estimator/baseline whichever way round the summary stores the pair.
        const StateJudgement j = judge_state(summary, c.id(), estimator, baseline, state);
        if (j.verdict == Verdict::Undefined) {
          row.push_back("n/a");
          continue;
        }
        ++judged;
        lost += j.verdict == Verdict::SecondBetter;
        won += j.verdict == Verdict::FirstBetter;
        const char* word = j.verdict == Verdict::SecondBetter  ? "LOSES"
                           : j.verdict == Verdict::FirstBetter ? "beats"
                           : j.verdict == Verdict::Equivalent  ? "equivalent"
                                                               : "inconclusive";
        row.push_back(std::string(word) + " (" + significant(j.ratio, 3) + " [" +
                      significant(j.lo, 3) + ", " + significant(j.hi, 3) + "])");
      }
      t.rows.push_back(std::move(row));
    }
    const std::string who = info(estimator).label;
    sentences.push_back(who +
                        (lost > 0 ? " LOSES to the baseline" : " does not lose to the baseline") +
                        " on " + std::to_string(lost) + " of " + std::to_string(judged) +
                        " case–states and beats it on " + std::to_string(won) + ".");
  }
  doc.paragraph(std::string("Each estimator against ") + info(baseline).name + " (" +
                info(baseline).description + ") on the same trials, by " + metric.label +
                ", by the rule of the findings: it loses on a state when the 95 % CI of the "
                "paired ratio lies entirely above 1 + δ (δ = " +
                significant(100 * summary.campaign.margin, 2) +
                " %), the Holm-adjusted Wilcoxon p-value is below " + significant(kAlpha, 2) +
                " and the baseline wins most trials; it beats the baseline in the mirror case, is "
                "equivalent when the CI lies inside [1/(1 + δ), 1 + δ], and is inconclusive "
                "otherwise; a case in which it diverged in any trial is a loss on every state.");
  doc.bullets(sentences);
  doc.table(std::move(t));
}

void error_section(Document& doc, const vocabulary::CampaignSummary& summary,
                   const std::vector<Case>& cases) {
  doc.heading(2, "Estimation errors", "errors");
  doc.paragraph(
      "Per state and metric over the trials where the metric is defined (diverged runs "
      "excluded): n, mean ± half-width of the 95 % confidence interval of the mean, and "
      "median [5 %, 95 % quantiles]. Steady RMSE and peak error cover [T_s, T]; RMSE, NRMSE "
      "and R² the whole horizon. The convergence time is the first time after which the error "
      "stays inside the case's band, the same for every estimator: max(k × σ_v, floor) for a "
      "measured state, max(k × rate_scale, floor) for one that is not ([metrics] "
      "convergence_band = k, rate_scale, convergence_floor); an exit that begins in the last "
      "convergence_dwell of the horizon is not judged (one outlier at the end is no loss of "
      "convergence). A trial still outside at the end is censored: counted as \"never\" "
      "beside n, left out of the mean, and ranked last in the median (which then reads "
      "\"never\" when half the trials are censored). NRMSE and R² are scale-dependent (they divide "
      "by the true "
      "state's range or variance, so the same error scores differently on a small and a large "
      "signal): they are kept for comparison with the paper's tables only.");
  std::vector<std::string> header{"State", "Metric"};
  for (vocabulary::EstimatorId e : summary.campaign.estimators) {
    const std::string label = info(e).label;
    header.insert(header.end(),
                  {"n " + label, label + " mean ± CI95", label + " median [p05, p95]"});
  }
  for (const Case& c : cases) {
    doc.heading(3, "Errors: " + case_title(c));
    Table t{"", header, {}};
    for (int state = 1; state <= 4; ++state)
      for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
        std::vector<std::string> row{
            "x" + std::to_string(state),
            std::string(m.label) + (m.scale_dependent ? " (scale-dependent)" : "")};
        for (vocabulary::EstimatorId e : summary.campaign.estimators) {
          const vocabulary::GroupCell* g = summary.group(c.id(), e, state, m.id);
          row.push_back(!g                ? "n/a"
                        : g->infinite > 0 ? std::to_string(g->stats.n) + " (+" +
                                                std::to_string(g->infinite) + " never)"
                                          : std::to_string(g->stats.n));
          row.push_back(g ? mean_ci(g->stats.mean, g->stats.ci95) : "n/a");
          row.push_back(median_range(g));
        }
        t.rows.push_back(std::move(row));
      }
    doc.table(std::move(t));
  }
}

void paired_section(Document& doc, const vocabulary::CampaignSummary& summary,
                    const std::vector<Case>& cases) {
  for (const auto& [estimator, reference] : summary.comparisons()) {
    const std::string a = info(estimator).label, b = info(reference).label;
    const std::string anchor =
        std::string("paired-") + info(estimator).name + "-" + info(reference).name;
    doc.heading(2, "Paired comparison " + detail::comparison_label(estimator, reference), anchor);
    doc.paragraph(a + " − " + b +
                  " on the same trials: mean difference ± 95 % CI, the share of "
                  "trials where " +
                  a + " is better (" + better_directions() +
                  "), and the two-sided Wilcoxon signed-rank p-value, from the exact null "
                  "distribution or the normal approximation as marked.");
    for (const Case& c : cases) {
      doc.heading(
          3, "Paired " + detail::comparison_label(estimator, reference) + ": " + case_title(c));
      Table t{"",
              {"State", "Metric", "n", "Mean difference ± CI95", a + " win rate", "Wilcoxon p",
               "p from", "Holm p"},
              {}};
      for (int state = 1; state <= 4; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
          const vocabulary::PairedCell* p = summary.pair(c.id(), estimator, reference, state, m.id);
          if (!p) {
            t.rows.push_back(
                {"x" + std::to_string(state), m.label, "n/a", "n/a", "n/a", "n/a", "n/a", "n/a"});
            continue;
          }
          const statistics::PairedComparison& cmp = p->comparison;
          t.rows.push_back(
              {"x" + std::to_string(state), m.label, std::to_string(cmp.n),
               mean_ci(cmp.mean_diff, cmp.ci95), significant(cmp.win_rate),
               detail::p_value_text(cmp.wilcoxon_p),
               cmp.wilcoxon_exact ? "exact" : "normal approx.",
               m.id == vocabulary::kHeadlineMetric ? detail::p_value_text(p->holm_p) : "—"});
        }
      doc.table(std::move(t));
    }
  }
}

/// A sweep point's values as written ("1, 0.001").
std::string point_values_text(const vocabulary::SweepPoint& p) {
  std::string values;
  for (double v : p.values) values += (values.empty() ? "" : ", ") + detail::compact(v);
  return values;
}

/// A sweep campaign's first section: what was swept, the robustness curves (or maps), the
/// crossovers and, per case, the winner at each point.
void sweep_section(Document& doc, const ReportInput& input,
                   const std::vector<FigureFile>& figures) {
  const vocabulary::CampaignSummary& summary = input.summary;
  const vocabulary::SweepInfo& sweep = summary.sweep;
  const vocabulary::MetricInfo& metric = info(vocabulary::kHeadlineMetric);
  doc.heading(2, "Robustness curves", "sweep");
  std::string axes;
  for (std::size_t a = 0; a < sweep.axes.size(); ++a) {
    std::string values;
    std::vector<double> seen;
    for (const vocabulary::SweepPoint& p : sweep.points)
      if (std::find(seen.begin(), seen.end(), p.values[a]) == seen.end()) {
        seen.push_back(p.values[a]);
        values += (values.empty() ? "" : ", ") + detail::compact(p.values[a]);
      }
    axes += std::string(a ? " and " : "") + sweep.axes[a].key + " over " +
            std::to_string(seen.size()) + " values (" + values +
            (sweep.axes[a].scale == "log" ? "; log scale" : "") + ")";
  }
  const vocabulary::CampaignInfo& campaign = summary.campaign;
  doc.paragraph("This campaign sweeps " + axes + ": " + std::to_string(sweep.points.size()) +
                " points, each running trial indices " + std::to_string(campaign.first_trial) +
                " to " + std::to_string(campaign.end_trial - 1) +
                " with the same random streams (common random numbers: a trial index draws the "
                "same random numbers at every point — the same payload fraction, ΔA direction "
                "and noise sequence, scaled by what the point sets — so differences between "
                "points and between estimators are paired). Every curve is the " +
                metric.label + " (mean ± 95 % CI over the point's trials).");
  Table infeasible{"Sweep points without a certified H∞ design (their trials are stored as failed)",
                   {"Point", "Values", "Reason"},
                   {}};
  for (const vocabulary::SweepPoint& p : sweep.points) {
    if (p.infeasible.empty()) continue;
    infeasible.rows.push_back({std::to_string(p.index), point_values_text(p), p.infeasible});
  }
  if (!infeasible.rows.empty()) doc.table(std::move(infeasible));
  for (const FigureFile& f : figures)
    if (f.case_index == detail::kSummaryFigure)
      doc.figure({f.stem, f.alt, f.caption, f.width, f.height});
  if (sweep.axes.size() == 1) {
    doc.heading(3, "Crossovers");
    Table table{
        "Where the ranking of a compared pair flips along " + sweep.axes[0].key +
            " (the zero of the linearly interpolated mean paired difference; the interval "
            "runs between the nearest points below and above where the difference's 95 % CI "
            "excludes zero, '≤'/'≥' where no such point exists before the sweep's end)",
        {"Case", "State", "Pair", "Crossover at", "Interval", "Better below", "Better above"},
        {}};
    for (const vocabulary::Crossover& c : sweep.crossovers)
      table.rows.push_back({c.where.label(), "x" + std::to_string(c.state),
                            detail::comparison_label(c.estimator, c.reference),
                            significant(c.at, 4),
                            std::string(c.lo_open ? "≤ " : "") + significant(c.lo, 4) + " … " +
                                (c.hi_open ? "≥ " : "") + significant(c.hi, 4),
                            info(c.better_below).label, info(c.better_above).label});
    if (table.rows.empty())
      doc.paragraph(
          "No crossover: along the sweep, the mean paired difference of every compared "
          "pair keeps its sign on every state (the ranking of each pair never flips).");
    else
      doc.table(std::move(table));
  }
  doc.heading(3, "Winner per point");
  const vocabulary::SummaryIndex index(summary);
  for (const vocabulary::Case& curve : summary.sweep_curves()) {
    Table table{std::string("Lowest mean ") + metric.label + " per point and state, " +
                    curve.label() + " (the runner-up's mean beside it)",
                {"Point", "Values", "x1", "x2", "x3", "x4"},
                {}};
    for (const vocabulary::SweepPoint& p : sweep.points) {
      std::vector<std::string> row{std::to_string(p.index), point_values_text(p)};
      for (int state = 1; state <= 4; ++state) {
        std::vector<std::pair<double, vocabulary::EstimatorId>> ranked;
        for (vocabulary::EstimatorId e : campaign.estimators) {
          const double m =
              detail::mean_of(index.group(curve.at_point(p.index), e, state, metric.id));
          if (std::isfinite(m)) ranked.push_back({m, e});
        }
        std::sort(ranked.begin(), ranked.end());
        if (ranked.empty()) {
          row.push_back(p.infeasible.empty() ? "n/a" : "infeasible");
          continue;
        }
        std::string cell =
            std::string(info(ranked[0].second).label) + " " + significant(ranked[0].first, 3);
        if (ranked.size() > 1)
          cell += " (" + std::string(info(ranked[1].second).label) + " " +
                  significant(ranked[1].first, 3) + ")";
        row.push_back(cell);
      }
      table.rows.push_back(std::move(row));
    }
    doc.table(std::move(table));
  }
  doc.paragraph(
      "Every statistic of every point (all metrics, the paired tests with Holm-adjusted "
      "p-values) is in summary.json and tables.csv; `hinfmc export` prints every trial row "
      "with its sweep_point.");
}

void failure_section(Document& doc, const ReportInput& input) {
  const vocabulary::CampaignSummary& summary = input.summary;
  doc.heading(2, "Failures and divergence", "failures");
  doc.paragraph("Failed trials: " + std::to_string(summary.failed_trials) + ".");
  Table reasons{"Failed trials by reason",
                {"Plant", "Scenario", "Measurement", "Reason", "Trials", "First trial"},
                {}};
  for (const vocabulary::FailureReason& r : summary.failure_reasons)
    reasons.rows.push_back(
        {r.where.plant, r.where.scenario,
         r.where.at_point(vocabulary::Case::kNoSweep) == r.where
             ? r.where.measurement
             : r.where.measurement + " (point " + std::to_string(r.where.sweep_point) + ")",
         r.reason, std::to_string(r.count), std::to_string(r.first_trial)});
  if (!reasons.rows.empty()) doc.table(std::move(reasons));

  Table diverged{"Trials in which an estimator diverged",
                 {"Plant", "Scenario", "Measurement", "Estimator", "Diverged trials"},
                 {}};
  for (const vocabulary::DivergenceCount& d : summary.diverged) {
    if (d.trials == 0 && summary.sweep.active()) continue;  // a sweep lists those that did
    diverged.rows.push_back({d.where.plant, d.where.scenario,
                             summary.sweep.active() ? d.where.measurement + " (point " +
                                                          std::to_string(d.where.sweep_point) + ")"
                                                    : d.where.measurement,
                             info(d.estimator).label, std::to_string(d.trials)});
  }
  if (!diverged.rows.empty()) doc.table(std::move(diverged));

  const vocabulary::MetricInfo& headline = info(vocabulary::kHeadlineMetric);
  std::size_t undefined = 0;
  for (const vocabulary::TrialRow& row : input.rows)
    undefined += std::isnan(row.value(vocabulary::kHeadlineMetric));
  doc.paragraph(std::to_string(undefined) + " of " + std::to_string(input.rows.size()) +
                " stored metric rows have no " + headline.label +
                " (diverged estimator); they are counted above and left out of every statistic "
                "and figure.");
}

void figure_section(Document& doc, const ReportInput& input, const std::vector<Case>& cases,
                    const std::vector<FigureFile>& figures) {
  doc.heading(2, "Figures", "figures");
  doc.paragraph(
      "Each figure is drawn by gnuplot from the data file of the same name in fig/ (.dat; "
      "the representative trial: .csv), as SVG and PNG.");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    doc.heading(3, "Figures: " + case_title(cases[i]));
    bool representative = false;
    for (const FigureFile& f : figures)
      if (f.case_index == i) {
        doc.figure({f.stem, f.alt, f.caption, f.width, f.height});
        representative = representative || f.stem.rfind("series_", 0) == 0;
      }
    if (!representative) {
      bool stored_empty = false;
      for (const auto& r : input.representative)
        stored_empty = stored_empty || (cases[i].holds(r) && r.rows.empty());
      doc.paragraph(stored_empty ? "The representative trial of this case has no stored samples."
                                 : "No representative trial series is stored for this case.");
    }
  }
}

}  // namespace

void write_campaign_report(const ReportInput& input, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::create_directories(dir, error);
  if (error)
    throw study::StorageFailure("cannot create the report directory " + dir + ": " +
                                error.message());
  // A killed report leaves its staging directory behind; the caller holds the campaign's
  // lock, so any staging directory here is such a leftover.
  for (const auto& entry : fs::directory_iterator(dir, error))
    if (entry.path().filename().string().rfind(".report-staging-", 0) == 0)
      fs::remove_all(entry.path(), error);
  // Everything is written into a staging directory beside the report and moved into place
  // only when complete: a failed gnuplot run or a full disk leaves the previous report whole.
  std::string pattern = dir + "/.report-staging-XXXXXX";
  if (!::mkdtemp(pattern.data()))
    throw study::StorageFailure("cannot create a staging directory in " + dir + ": " +
                                std::strerror(errno));
  const std::string staging = pattern;
  try {
    fs::create_directory(staging + "/fig");
    const std::vector<Case> cases = detail::report_cases(input);
    const std::vector<FigureFile> figures = detail::draw_figures(input, cases, staging + "/fig");
    // gnuplot titles each SVG curve with its data file's path: the staging path would make
    // the report's bytes depend on a random name. The figure's own directory is left out.
    for (const auto& entry : fs::directory_iterator(staging + "/fig"))
      if (entry.path().extension() == ".svg") {
        std::ifstream in(entry.path(), std::ios::binary);
        const std::string svg{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        const std::string prefix = staging + "/fig/";
        std::string cleaned;
        for (std::size_t at = 0;;) {
          const std::size_t found = svg.find(prefix, at);
          cleaned.append(svg, at, found == std::string::npos ? std::string::npos : found - at);
          if (found == std::string::npos) break;
          at = found + prefix.size();
        }
        if (cleaned.size() != svg.size()) detail::write_text(entry.path().string(), cleaned);
      }
    detail::write_text(staging + "/tables.tex", detail::latex_tables(input.summary, cases));
    detail::write_text(staging + "/tables.csv", detail::csv_tables(input.summary));

    Document doc;
    const vocabulary::CampaignInfo& campaign = input.summary.campaign;
    doc.heading(1, input.title);
    const std::string campaign_name =
        campaign.name.empty() ? std::string("(unnamed)") : campaign.name;
    if (input.summary.sweep.active()) {
      doc.paragraph("Sweep campaign " + campaign_name + ": " +
                    std::to_string(campaign.trials_stored) + " trial indices stored, each run at " +
                    std::to_string(input.summary.sweep.points.size()) + " sweep points on " +
                    std::to_string(input.summary.sweep_curves().size()) +
                    " plant × scenario × measurement cases. Every number below is read from the "
                    "campaign's stored results; the settings are in the appendix.");
      if (const std::string answer = find_findings(input.summary).answer; !answer.empty())
        doc.paragraph("The answer. " + answer);
      sweep_section(doc, input, figures);
      design_section(doc, input);
      calibration_section(doc, input);
      failure_section(doc, input);
    } else {
      doc.paragraph("Campaign " + campaign_name + ": " + std::to_string(campaign.trials_stored) +
                    " trials stored on " + std::to_string(cases.size()) +
                    " plant × scenario × measurement cases. Every number below is read from the "
                    "campaign's stored results; the settings are in the appendix.");
      findings_section(doc, input, figures);
      baseline_section(doc, input.summary, cases);
      design_section(doc, input);
      calibration_section(doc, input);
      error_section(doc, input.summary, cases);
      paired_section(doc, input.summary, cases);
      failure_section(doc, input);
      figure_section(doc, input, cases, figures);
    }
    settings_section(doc, input.summary);
    detail::write_text(staging + "/report.md", doc.markdown());
    detail::write_text(staging + "/report.html", doc.html(input.title));

    // Figures first and the pages last, so a page never links a figure not yet in place.
    fs::create_directories(fs::path(dir) / "fig");
    for (const auto& entry : fs::directory_iterator(staging + "/fig"))
      fs::rename(entry.path(), fs::path(dir) / "fig" / entry.path().filename());
    for (const char* name : {"tables.tex", "tables.csv", "report.md", "report.html"})
      fs::rename(fs::path(staging) / name, fs::path(dir) / name);
    fs::remove_all(staging);
  } catch (...) {
    fs::remove_all(staging, error);
    throw;
  }
}

}  // namespace hinfmc::reports
