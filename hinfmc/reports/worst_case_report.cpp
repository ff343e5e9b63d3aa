#include "hinfmc/reports/worst_case_report.hpp"

#include <sstream>

#include "hinfmc/reports/document.hpp"
#include "hinfmc/reports/gnuplot.hpp"
#include "hinfmc/reports/trial_figure.hpp"

namespace hinfmc::reports {

namespace {

/// Six significant digits, as the page and the console show a number.
std::string number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

std::string title_of(const WorstCaseReportInput& input) {
  return input.estimator_label + " worst case, " + input.case_label + ", " + input.objective;
}

std::string monte_carlo_sentence(const WorstCaseReportInput& input) {
  const WorstCaseMonteCarlo& mc = *input.monte_carlo;
  return " The Monte Carlo maximum of the same objective over " + std::to_string(mc.trials) +
         " trials of " + mc.campaign + " is " + number(mc.max) + " (trial " +
         std::to_string(mc.max_trial) + "): the search found " + number(input.value / mc.max) +
         " times it." +
         (mc.replayed_exactly
              ? " The search ran on that trial's noise and its first start "
                "replays it bit for bit; the other starts are the next-worst "
                "trials' payload and ΔA₀ under the same noise."
              : " The search ran on the noise of trial " + std::to_string(input.noise_trial) +
                    ", so the Monte Carlo maximum is a comparison, not a start "
                    "it replays.");
}

std::string verdict_of(const WorstCaseReportInput& input) {
  std::string verdict = "The worst " + input.objective + " found is " + number(input.value) +
                        (input.diverged ? " (the estimator diverged)" : "") + ", after " +
                        std::to_string(input.evaluations) + " evaluations (found by the " +
                        input.found_by + " stage).";
  if (input.monte_carlo) verdict += monte_carlo_sentence(input);
  return verdict;
}

std::string certificate_paragraph(const WorstCaseCertificate& c) {
  if (!c.covered)
    return "The worst trial lies outside the certified set (uncertainty norm " +
           number(c.uncertainty_norm) + " > L_φ = " + number(c.L_phi) +
           " or the multibody plant): γ = " + number(c.gamma) +
           " makes no claim about it. Use --certified-set to search inside it.";
  if (c.violation)
    return "CERTIFICATE VIOLATION: inside the certified set (uncertainty norm " +
           number(c.uncertainty_norm) + " <= L_φ = " + number(c.L_phi) +
           ") the empirical L2 gain " + number(c.l2_gain) +
           " exceeds the certified γ = " + number(c.gamma) +
           "; the trial is in series.csv and the figure below.";
  return "Inside the certified set the worst empirical L2 gain found, " + number(c.l2_gain) +
         ", stays below the certified γ = " + number(c.gamma) + " (ratio " +
         number(c.l2_gain / c.gamma) + ").";
}

std::string certificate_line(const WorstCaseCertificate& c) {
  return "certified gamma " + number(c.gamma) + ", worst L2 gain " + number(c.l2_gain) +
         (c.covered ? " (inside" : " (outside") + " the certified set)" +
         (c.violation ? ": CERTIFICATE VIOLATION" : "");
}

Table parameters_table(const WorstCaseReportInput& input) {
  return {"The worst parameters (noise streams of trial " + std::to_string(input.noise_trial) +
              ", seed " + std::to_string(input.seed) + ")",
          {"Quantity", "Value"},
          {{"payload (kg)", number(input.payload)},
           {"‖ΔA₀‖₂", number(input.delta_a_norm)},
           {"uncertainty norm", number(input.uncertainty_norm)},
           {"covered by the certificate", input.covered ? "yes" : "no"},
           {"objective (replayed)", number(input.replayed_value)}}};
}

}  // namespace

WorstCaseReport worst_case_report(const WorstCaseReportInput& input) {
  WorstCaseReport report;
  report.title = title_of(input);
  report.verdict = verdict_of(input);
  Document doc;
  doc.heading(1, report.title);
  doc.paragraph(report.verdict);
  if (input.certificate) {
    doc.paragraph(certificate_paragraph(*input.certificate));
    report.certificate_line = certificate_line(*input.certificate);
  }
  doc.table(parameters_table(input));
  doc.figure({"worst_trial", "The trial at the worst parameters",
              "The true state and the estimates of the trial at the worst parameters found.", 900,
              1100});
  doc.figure({"history", "Objective per evaluation",
              "Every objective evaluation in order (starts, global CRS2 stage, local BOBYQA "
              "polish) and the best so far.",
              900, 500});
  report.markdown = doc.markdown();
  report.html = doc.html(report.title);
  return report;
}

void draw_worst_case_figures(const WorstCaseReportInput& input, const std::string& dir) {
  plot_trial_series(dir + "/series.csv", dir + "/fig/worst_trial", title_of(input),
                    input.estimators, input.samples);
  plot(
      "set encoding utf8\nset grid\nset key bottom right\nset xlabel 'evaluation'\n"
      "set ylabel " +
          gnuplot_string(input.objective) +
          "\n"
          "set datafile separator ','\nplot " +
          gnuplot_path(dir + "/history.csv") +
          " using 1:3 skip 1 with points pt 7 ps 0.4 lc rgb '#999999' title "
          "'evaluation', '' using 1:4 skip 1 with lines lw 2 lc rgb '#b2182b' title "
          "'best so far'\n",
      dir + "/fig/history", 900, 500);
}

}  // namespace hinfmc::reports
