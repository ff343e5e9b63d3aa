// write_reproduction() on a synthetic input whose Monte Carlo means the test places on
// either side of each paper value: the HTML page is well formed and loads nothing remote
// (check_html.py, an independent parser), every published value of paper_tables.json is
// printed in its cell, "inside" is "yes" exactly when |paper − mean| <= ci95 (and "n/a"
// without a group), groups of other plants are ignored, the gaps section has its seven
// numbered items, and the unbounded LMI's status and reason appear, escaped.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "hinfmc/reports/reproduction_report.hpp"

namespace {

namespace fs = std::filesystem;
using hinfmc::reports::OrderedJson;
using hinfmc::reports::ReproducedSettings;
using hinfmc::reports::ReproductionInput;

const char* const kMetrics[3] = {"rmse", "nrmse", "r2"};
const char* const kMetricLabels[3] = {"RMSE", "NRMSE (%)", "R²"};
const char* const kEstimators[2] = {"hinf", "ekf"};
const std::string kReason = "dual infeasible <Ipopt> & γ → 0 as ‖L‖ grows";

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs a command, returns (exit status, stdout).
std::pair<int, std::string> run(const std::string& command) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return {-1, ""};
  std::string out;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// Where the Monte Carlo mean of one cell is placed, in units of its ci95 away from the
/// paper value: |offset| < 1 puts the paper value inside the CI, > 1 outside. Margins are
/// wide, so rounding cannot move a value across the boundary.
double offset_in_ci(const std::string& label, int table, int state, int metric, int estimator) {
  // The one cell built both ways on purpose: Table 1, x1, RMSE, H∞.
  if (table == 1 && state == 1 && metric == 0 && estimator == 0)
    return label == "paper-faithful" ? 0.5 : -2.0;
  const double cycle[7] = {0.25, -0.6, 1.5, -2.5, 0.9, -1.2, 0.0};
  const int shift = label == "paper-faithful" ? 0 : 3;
  return cycle[(table * 5 + state * 3 + metric * 2 + estimator + shift) % 7];
}

double ci_of(double paper) {
  return 0.1 * std::abs(paper) + 1e-3;
}

/// The rigorous settings lack this one group, so its cell has no mean.
bool missing(const std::string& label, const std::string& scenario, const std::string& estimator,
             int state, const std::string& metric) {
  return label == "rigorous" && scenario == "paper-2" && estimator == "ekf" && state == 4 &&
         metric == "r2";
}

hinfmc::vocabulary::GroupCell group(const std::string& plant, const std::string& scenario,
                                    const std::string& estimator, int state,
                                    const std::string& metric, double mean, double ci95) {
  hinfmc::statistics::Summary stats;
  stats.n = 25;
  stats.mean = mean;
  stats.ci95 = ci95;
  return {{plant, scenario},
          *hinfmc::vocabulary::find_estimator(estimator),
          state,
          *hinfmc::vocabulary::find_metric(metric),
          stats};
}

ReproducedSettings make_settings(const std::string& label, double gamma) {
  const OrderedJson& paper = hinfmc::reports::paper_values();
  ReproducedSettings s;
  s.label = label;
  s.description = "Synthetic " + label + " settings.";
  s.campaign_dir = label;
  std::vector<hinfmc::vocabulary::GroupCell> groups;
  for (const auto& table : paper["tables"]) {
    const std::string scenario = table["scenario"];
    for (const auto& row : table["rows"])
      for (int m = 0; m < 3; ++m)
        for (int e = 0; e < 2; ++e) {
          const int state = row["state"];
          const double p = row[kMetrics[m]][e];
          // Another plant's group first, with a mean that would flip every "inside": the
          // reproduction must read the nlpv plant only.
          groups.push_back(group("multibody", scenario, kEstimators[e], state, kMetrics[m],
                                 p + 50 * ci_of(p), ci_of(p)));
          if (missing(label, scenario, kEstimators[e], state, kMetrics[m])) continue;
          const double offset = offset_in_ci(label, table["table"], state, m, e);
          groups.push_back(group("nlpv", scenario, kEstimators[e], state, kMetrics[m],
                                 p + offset * ci_of(p), ci_of(p)));
        }
  }
  s.summary.campaign.name = label;
  s.summary.groups = groups;
  for (const char* scenario : {"paper-1", "paper-2"})
    for (int e = 0; e < 2; ++e)
      for (int state = 1; state <= 4; ++state) {
        hinfmc::vocabulary::TrialRow row;
        row.plant = "nlpv";
        row.scenario = scenario;
        row.estimator = *hinfmc::vocabulary::find_estimator(kEstimators[e]);
        row.state = state;
        for (int m = 0; m < 3; ++m)
          row.values[hinfmc::vocabulary::index_of(*hinfmc::vocabulary::find_metric(kMetrics[m]))] =
              0.001 * (100 * (e + 1) + 10 * m + state);
        s.seeded_run.push_back(row);
      }
  // ‖L₁‖_F = √30 ≈ 5.477 is the larger gain.
  s.design = {{"formulation", label == "rigorous" ? "bounded-real" : "paper-lmi-21"},
              {"objective", "min gamma"},
              {"gamma", gamma},
              {"L", {{{1.0, 2.0}, {3.0, 4.0}}, {{0.0, 1.0}, {1.0, 0.0}}}},
              {"certificate", {{"feasible", true}}}};
  return s;
}

ReproductionInput make_input() {
  ReproductionInput in;
  in.faithful = make_settings("paper-faithful", 0.2251);
  in.rigorous = make_settings("rigorous", 0.8125);
  in.unnormalized_paper_lmi = {{"formulation", "paper-lmi-21"},
                               {"solver", {{"status", "unbounded"}, {"reason", kReason}}},
                               {"unboundedness",
                                {{"gamma", {0.1, 0.01, 0.001}},
                                 {"max_gain_norm", {12.5, 125.0, 1250.0}},
                                 {"max_eigenvalue", {-0.002, -0.0002, -2e-05}}}}};
  in.kappa_sweep = {{{"kappa", 10}, {"gamma", 0.61}, {"max_gain_norm", 9.5}},
                    {{"kappa", 100}, {"gamma", 0.23}, {"max_gain_norm", 97.25}}};
  in.vertices = {
      {{"q", {0.0, 0.5}},
       {"A", {{0, 1, 0, 0}, {-12.5, -0.25, 3, 0}, {0, 0, 0, 1}, {4, 0, -20.125, -0.5}}}},
      {{"q", {0.5, 1.0}},
       {"A", {{0, 1, 0, 0}, {-10.75, -0.25, 2.5, 0}, {0, 0, 0, 1}, {3.5, 0, -18, -0.5}}}}};
  in.lipschitz = {{"phi", {{"pairwise_eq26", 0.4987}, {"jacobian_norm", 0.5}}},
                  {"arm_remainder", {{"pairwise_eq26", 2.031}, {"jacobian_norm", 2.2}}},
                  {"L_phi", {{"eq29_as_printed", 0.1375}, {"spectral_payload", 0.0625}}}};
  in.fairness = {
      {"clip",
       {{"clip", 3.14159},
        {"scenarios",
         {{"paper-1",
           {{"share_outside", {0.125, 0.375, 0.0, 0.5}}, {"max_abs", {4.5, 10.5, 2.0, 16.25}}}}}}}},
      {"covariance_step",
       {{"paper", {{"trials", 50}, {"diverged", 50}, {"median_divergence_time", 0.04}}},
        {"discrete", {{"trials", 50}, {"diverged", 0}, {"median_divergence_time", nullptr}}},
        {"q_d", 2.5e-09},
        {"r", 9e-06}}},
      {"paper_q_d", 5e-05},
      {"matched_q_d", 2.5e-09}};
  in.rigorous.calibration = {{{"plant", "nlpv"},
                              {"scenario", "paper-1"},
                              {"ekf", {{"chosen", {{"q_d", 3.1623e-07}, {"criterion", 0.0125}}}}}}};
  in.seed = 20240601;
  in.trials = 25;
  in.seconds = 3.25;
  return in;
}

/// The cells of a Markdown table row, unescaped enough for numbers and the labels used
/// here ("| a | b |" → {"a", "b"}; an escaped "\|" stays inside its cell).
std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      const auto first = cell.find_first_not_of(' ');
      cells.push_back(first == std::string::npos ? "" : cell.substr(first));
      cells.back().erase(cells.back().find_last_not_of(' ') + 1);
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return cells;
}

/// The lines of the section under the heading line `heading` (up to the next heading of
/// any level).
std::vector<std::string> section(const std::string& md, const std::string& heading) {
  std::vector<std::string> lines;
  const auto start = md.find("\n" + heading + "\n");
  if (start == std::string::npos) return lines;
  std::istringstream in(md.substr(start + heading.size() + 2));
  for (std::string line; std::getline(in, line) && line.rfind("#", 0) != 0;) lines.push_back(line);
  return lines;
}

/// The table rows of a section keyed by "x<state> <metric label>".
std::map<std::string, std::vector<std::string>> table_rows(const std::vector<std::string>& lines) {
  std::map<std::string, std::vector<std::string>> rows;
  for (const std::string& line : lines)
    if (line.rfind("| x", 0) == 0) {
      const auto cells = split_cells(line);
      if (cells.size() >= 2) rows[cells[0] + " " + cells[1]] = cells;
    }
  return rows;
}

class Reproduction : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    input_ = new ReproductionInput(make_input());
    std::string pattern = (fs::temp_directory_path() / "hinfmc-reproduction-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = new fs::path(pattern);
    hinfmc::reports::write_reproduction(*input_, (*dir_ / "out").string());
    md_ = new std::string(read(*dir_ / "out" / "reproduction.md"));
    html_ = new std::string(read(*dir_ / "out" / "reproduction.html"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete html_;
    delete md_;
    delete dir_;
    delete input_;
  }
  static ReproductionInput* input_;
  static fs::path* dir_;
  static std::string *md_, *html_;
};
ReproductionInput* Reproduction::input_ = nullptr;
fs::path* Reproduction::dir_ = nullptr;
std::string* Reproduction::md_ = nullptr;
std::string* Reproduction::html_ = nullptr;

TEST_F(Reproduction, HtmlIsWellFormedAndLoadsNothingRemote) {
  const auto [status, refs] = run(std::string("python3 ") + HINFMC_CHECK_HTML + " '" +
                                  (*dir_ / "out" / "reproduction.html").string() + "'");
  EXPECT_EQ(status, 0) << "check_html.py rejected reproduction.html";
  EXPECT_EQ(refs, "") << "the page references no file";
  EXPECT_NE(html_->find("<title>hinfmc — reproduction of the paper</title>"), std::string::npos);
  for (const char* name : {"reproduction.md.tmp", "reproduction.html.tmp"})
    EXPECT_FALSE(fs::exists(*dir_ / "out" / name)) << name;
}

TEST_F(Reproduction, EveryPaperValueIsPrintedAndInsideMeansWithinTheCi) {
  const OrderedJson& paper = hinfmc::reports::paper_values();
  int cells_checked = 0, yes = 0, no = 0;
  for (const ReproducedSettings* s : {&input_->faithful, &input_->rigorous})
    for (const auto& table : paper["tables"]) {
      const int number = table["table"];
      const std::string scenario = table["scenario"];
      const std::string heading =
          "### Table " + std::to_string(number) + " (" + scenario + "), " + s->label;
      const auto lines = section(*md_, heading);
      ASSERT_FALSE(lines.empty()) << heading;
      const auto rows = table_rows(lines);
      ASSERT_EQ(rows.size(), 12u) << heading;
      int inside = 0, defined = 0;
      for (const auto& row : table["rows"]) {
        const int state = row["state"];
        for (int m = 0; m < 3; ++m) {
          const std::string key = "x" + std::to_string(state) + " " + kMetricLabels[m];
          const auto found = rows.find(key);
          ASSERT_NE(found, rows.end()) << heading << ": " << key;
          const std::vector<std::string>& cells = found->second;
          ASSERT_EQ(cells.size(), 10u) << heading << ": " << key;
          for (int e = 0; e < 2; ++e) {
            const std::string where = heading + ": " + key + " " + kEstimators[e];
            const double p = row[kMetrics[m]][e];
            // The paper values have at most four significant digits, so the printed text
            // reads back as the same double.
            EXPECT_EQ(std::strtod(cells[2 + 4 * e].c_str(), nullptr), p) << where;
            const double seeded = 0.001 * (100 * (e + 1) + 10 * m + state);
            EXPECT_NEAR(std::strtod(cells[3 + 4 * e].c_str(), nullptr), seeded, 5e-4 * seeded)
                << where;
            const std::string& verdict = cells[5 + 4 * e];
            ++cells_checked;
            if (missing(s->label, scenario, kEstimators[e], state, kMetrics[m])) {
              EXPECT_EQ(verdict, "n/a") << where;
              EXPECT_EQ(cells[4 + 4 * e], "n/a ± n/a") << where;
              continue;
            }
            const double mean = p + offset_in_ci(s->label, number, state, m, e) * ci_of(p);
            const bool expected = std::abs(p - mean) <= ci_of(p);
            EXPECT_EQ(verdict, expected ? "yes" : "no") << where << " mean " << mean;
            ++defined;
            inside += expected;
            (expected ? yes : no) += 1;
          }
        }
      }
      const std::string count = std::to_string(inside) + " of " + std::to_string(defined) +
                                " paper values lie inside our 95 % CI.";
      bool found = false;
      for (const std::string& line : lines) found = found || line == count;
      EXPECT_TRUE(found) << heading << ": expected the line \"" << count << "\"";
    }
  EXPECT_EQ(cells_checked, 2 * 2 * 4 * 3 * 2);
  // Both verdicts occur, so the check above could fail either way.
  EXPECT_GT(yes, 10);
  EXPECT_GT(no, 10);
}

TEST_F(Reproduction, TheCellBuiltBothWaysFlips) {
  // Table 1, x1, RMSE, H∞: the faithful mean is 0.5 CI from the paper value, the rigorous
  // one 2 CI.
  const auto faithful = table_rows(section(*md_, "### Table 1 (paper-1), paper-faithful"));
  const auto rigorous = table_rows(section(*md_, "### Table 1 (paper-1), rigorous"));
  ASSERT_EQ(faithful.count("x1 RMSE"), 1u);
  ASSERT_EQ(rigorous.count("x1 RMSE"), 1u);
  EXPECT_EQ(faithful.at("x1 RMSE")[5], "yes");
  EXPECT_EQ(rigorous.at("x1 RMSE")[5], "no");
  // 0.0334 ± (0.1·0.0334 + 0.001): mean 0.0334 + 0.5·0.00434 = 0.03557.
  EXPECT_EQ(faithful.at("x1 RMSE")[4], "0.03557 ± 0.0043");
}

TEST_F(Reproduction, TheGapsSectionHasTwelveNumberedItems) {
  const std::string gaps = "\n## The paper's gaps and inconsistencies, and what the suite did\n";
  const auto start = md_->find(gaps);
  ASSERT_NE(start, std::string::npos);
  std::istringstream in(md_->substr(start + gaps.size()));
  std::vector<std::string> items;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) break;
    if (line.rfind("### ", 0) == 0) items.push_back(line.substr(4));
  }
  ASSERT_EQ(items.size(), 12u);  // the paper's 7 (DESIGN.md §6), then 5 of DESIGN.md §11
  for (std::size_t i = 0; i < items.size(); ++i)
    EXPECT_EQ(items[i].rfind(std::to_string(i + 1) + ". ", 0), 0u) << items[i];

  const auto html_start = html_->find("<h2>The paper&#39;s gaps and inconsistencies");
  ASSERT_NE(html_start, std::string::npos);
  std::size_t h3 = 0;
  for (auto at = html_->find("<h3>", html_start); at != std::string::npos;
       at = html_->find("<h3>", at + 1))
    ++h3;
  EXPECT_EQ(h3, 12u);
}

/// The section under the first heading line that starts with `prefix`, each line with the
/// Markdown escapes removed ("Q\\_d" → "Q_d"), one string.
std::string section_text(const std::string& md, const std::string& prefix) {
  const auto start = md.find("\n" + prefix);
  if (start == std::string::npos) return "";
  std::istringstream in(md.substr(md.find('\n', start + 1) + 1));
  std::string text;
  for (std::string line; std::getline(in, line) && line.rfind("#", 0) != 0;) {
    for (std::size_t i = 0; i < line.size(); ++i)
      if (!(line[i] == '\\' && i + 1 < line.size() &&
            std::ispunct(static_cast<unsigned char>(line[i + 1]))))
        text += line[i];
    text += "\n";
  }
  return text;
}

TEST_F(Reproduction, TheFairnessGapsPrintTheirEvidence) {
  // 8: the clip against the share of samples outside it (x2 37.5 %, max |x4| 16.25).
  const std::string clip = section_text(*md_, "### 8. ");
  EXPECT_NE(clip.find("| paper-1 | 12.5 % | 37.5 % | 0.0 % | 50.0 % | 4.5 | 10.5 | 2 | 16.25 |"),
            std::string::npos)
      << clip;
  // 9: divergence counts of both covariance steps.
  const std::string covariance = section_text(*md_, "### 9. ");
  EXPECT_NE(covariance.find("| Euler (as printed) | 50 | 50 | 0.04 |"), std::string::npos)
      << covariance;
  EXPECT_NE(covariance.find("| discrete ΦPΦᵀ + Q_d, Joseph update | 50 | 0 | n/a |"),
            std::string::npos)
      << covariance;
  // 10: the tuned Q of the rigorous settings' calibration.
  const std::string q = section_text(*md_, "### 10. ");
  EXPECT_NE(q.find("| nlpv paper-1 | 3.162e-07 | 0.0125 |"), std::string::npos) << q;
  // 11: x̂ = y against both estimators, from the summaries' groups and pairs.
  const std::string baseline = section_text(*md_, "### 11. ");
  EXPECT_NE(baseline.find("| rigorous | paper-1 | x1 |"), std::string::npos) << baseline;
  EXPECT_NE(baseline.find("0.8125"), std::string::npos);  // the rigorous γ, against 1
}

TEST_F(Reproduction, TheUnboundedLmiShowsItsStatusReasonAndEvidence) {
  EXPECT_NE(md_->find("C = I, no normalization, no disk): unbounded. Reason: dual infeasible "
                      "\\<Ipopt\\> \\& γ → 0 as ‖L‖ grows"),
            std::string::npos);
  EXPECT_NE(html_->find("C = I, no normalization, no disk): unbounded. Reason: dual infeasible "
                        "&lt;Ipopt&gt; &amp; γ → 0 as ‖L‖ grows"),
            std::string::npos);
  EXPECT_EQ(html_->find("<Ipopt>"), std::string::npos);
  for (const char* row :
       {"| 0.1 | 12.5 | -0.002 |", "| 0.01 | 125 | -0.0002 |", "| 0.001 | 1250 | -2e-05 |",
        "| 10 | 0.61 | 9.5 |", "| 100 | 0.23 | 97.25 |"})
    EXPECT_NE(md_->find(row), std::string::npos) << row;
  // The suite's answer to it, as a list.
  EXPECT_NE(md_->find("\n- it refuses to \"solve\" LMI (21) unnormalized;\n- the paper-faithful "),
            std::string::npos);
  EXPECT_NE(html_->find("<ul>\n<li>it refuses to &quot;solve&quot; LMI (21) unnormalized;</li>\n"),
            std::string::npos);
}

TEST_F(Reproduction, DesignsAndVerticesAreReported) {
  // Certified designs: γ and the largest gain's Frobenius norm √30.
  EXPECT_NE(html_->find("γ = 0.2251, max ‖Lᵢ‖_F = 5.477, certificate feasible: yes"),
            std::string::npos);
  EXPECT_NE(html_->find("γ = 0.8125, max ‖Lᵢ‖_F = 5.477, certificate feasible: yes"),
            std::string::npos);
  // The vertices verbatim in fixed width: a fenced block in Markdown, <pre> in HTML.
  const std::string vertex =
      "q = (0, 0.5) rad\nA =\n"
      "     0.0000     1.0000     0.0000     0.0000\n"
      "   -12.5000    -0.2500     3.0000     0.0000\n"
      "     0.0000     0.0000     0.0000     1.0000\n"
      "     4.0000     0.0000   -20.1250    -0.5000\n";
  EXPECT_NE(md_->find("\n```\n" + vertex + "```\n"), std::string::npos);
  EXPECT_NE(html_->find("<pre>" + vertex + "</pre>"), std::string::npos);
  EXPECT_NE(md_->find("q = (0.5, 1) rad"), std::string::npos);
  // Lipschitz estimates of item 6.
  EXPECT_NE(md_->find("Φ = 0.5 sin(x): 0.4987 / 0.5 (exact 0.5)"), std::string::npos);
  EXPECT_NE(md_->find("L\\_φ by eq. (29) as printed: 0.1375"), std::string::npos);
}

}  // namespace
