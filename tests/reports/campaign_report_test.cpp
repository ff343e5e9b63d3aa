// write_campaign_report() on a synthetic campaign whose statistics the test computes itself:
// the files exist and are what they claim (PNG, SVG), the HTML page is well formed and
// loads nothing remote (checked by an independent parser, check_html.py), the numbers printed
// equal the summary handed in, the figures' data agree with an independent recomputation
// from the rows, text is escaped, and a failure leaves the previous report untouched.
#include "hinfmc/reports/campaign_report.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "hinfmc/reports/report_figures.hpp"

namespace {

namespace fs = std::filesystem;
using hinfmc::reports::OrderedJson;
using hinfmc::reports::ReportInput;
namespace vocabulary = hinfmc::vocabulary;

/// The test's own row: the values it generates and checks the figures against.
struct MetricRow {
  long long trial = 0;
  std::string plant, scenario, estimator;
  int state = 1;
  double payload = 0, delta_a_norm = 0;
  double rmse = 0, nrmse = 0, r2 = 0;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kMetrics[6] = {"steady_rmse",      "rmse",  "peak_error",
                                 "convergence_time", "nrmse", "r2"};
const char* const kEstimators[2] = {"hinf", "ekf"};
const char* const kKinds[5] = {"box_steady_rmse", "hist_diff_hinf-ekf", "robust_payload",
                               "robust_delta_a", "convergence"};
const std::string kFailureReason = "Ipopt <restoration> & \"failed\"";

struct TestCase {
  std::string plant, scenario, key;
  int trials;
};
const std::vector<TestCase> kCases = {{"nlpv", "paper-1", "nlpv_paper-1_full", 12},
                                      {"nlpv", "paper-2", "nlpv_paper-2_full", 12},
                                      {"multibody", "paper-1", "multibody_paper-1_full", 12},
                                      {"multibody", "paper-2", "multibody_paper-2_full", 1}};

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

OrderedJson number_or_null(double v) {
  return std::isfinite(v) ? OrderedJson(v) : OrderedJson();
}

double quantile7(const std::vector<double>& sorted, double p) {
  const double h = (sorted.size() - 1) * p;
  const auto j = static_cast<std::size_t>(std::floor(h));
  return j + 1 < sorted.size() ? sorted[j] + (h - j) * (sorted[j + 1] - sorted[j]) : sorted[j];
}

double t975(std::size_t n) {
  return boost::math::quantile(boost::math::students_t_distribution<double>(n - 1.0), 0.975);
}

/// n, mean, std, ci95 and quantiles by the two-pass textbook formulas (independent of the
/// report's Welford update).
OrderedJson describe(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  double mean = kNaN, sd = kNaN, ci = kNaN;
  if (n > 0) {
    mean = 0;
    for (double x : v) mean += x;
    mean /= n;
  }
  if (n > 1) {
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    sd = std::sqrt(ss / (n - 1));
    ci = t975(n) * sd / std::sqrt(static_cast<double>(n));
  }
  auto q = [&](double p) { return n ? quantile7(v, p) : kNaN; };
  return {{"n", n},
          {"mean", number_or_null(mean)},
          {"std", number_or_null(sd)},
          {"ci95", number_or_null(ci)},
          {"min", number_or_null(q(0))},
          {"p05", number_or_null(q(0.05))},
          {"median", number_or_null(q(0.5))},
          {"p95", number_or_null(q(0.95))},
          {"max", number_or_null(q(1))}};
}

double payload_of(int trial) {
  return 0.05 + 0.09 * ((trial * 5) % 11);
}
double delta_a_of(int trial) {
  return 0.01 * ((trial * 3) % 7);
}

std::vector<MetricRow> make_rows() {
  std::vector<MetricRow> rows;
  for (std::size_t c = 0; c < kCases.size(); ++c)
    for (int t = 0; t < kCases[c].trials; ++t)
      for (int e = 0; e < 2; ++e)
        for (int j = 1; j <= 4; ++j) {
          MetricRow r;
          r.trial = t;
          r.plant = kCases[c].plant;
          r.scenario = kCases[c].scenario;
          r.estimator = kEstimators[e];
          r.state = j;
          r.payload = payload_of(t);
          r.delta_a_norm = delta_a_of(t);
          // The EKF is worse on average but not on every trial, so win rates are fractional.
          r.rmse = 0.02 * j + 0.01 * c + 0.03 * e + 0.004 * ((t * 7 + j * 3 + e * 5) % 11) +
                   0.01 * r.payload;
          r.nrmse = 100 * r.rmse / 2.5;
          r.r2 = 1 - r.rmse;
          const bool diverged =
              (c == 1 && t == 5 && e == 1 && j == 3) || (c == 3 && e == 1 && j == 4);
          if (diverged) r.rmse = r.nrmse = r.r2 = kNaN;
          rows.push_back(r);
        }
  return rows;
}

/// The test's `rmse` is the headline (steady-state RMSE); the other metrics follow from it.
double metric_of(const MetricRow& r, const std::string& metric) {
  if (metric == "steady_rmse") return r.rmse;
  if (metric == "rmse") return 1.5 * r.rmse;
  if (metric == "peak_error") return 3 * r.rmse;
  if (metric == "convergence_time") return std::isnan(r.rmse) ? kNaN : 0.01 * (1 + r.trial % 5);
  return metric == "nrmse" ? r.nrmse : r.r2;
}

std::vector<double> values(const std::vector<MetricRow>& rows, const TestCase& c,
                           const std::string& estimator, int state, const std::string& metric) {
  std::vector<double> out;
  for (const MetricRow& r : rows)
    if (r.plant == c.plant && r.scenario == c.scenario && r.estimator == estimator &&
        r.state == state && std::isfinite(metric_of(r, metric)))
      out.push_back(metric_of(r, metric));
  return out;
}

OrderedJson make_summary(const std::vector<MetricRow>& rows) {
  OrderedJson summary;
  summary["campaign"] = {{"name", "synthetic <campaign> & co"},
                         {"seed", 42},
                         {"trials", 13},
                         {"shard", "0/1"},
                         {"trial_range", {0, 13}},
                         {"trials_stored", 12},
                         {"version", "0.1.0"},
                         {"started_at", "2026-01-02T03:04:05Z"},
                         {"finished_at", nullptr},
                         {"config_source", "tests/reports"},
                         {"config",
                          {{"arm", {{"link_mass", {2.0, 1.5}}, {"payload", 0.5}}},
                           {"ekf", {{"q", 0.005}, {"variant", "paper"}}},
                           {"scenario", OrderedJson::object()}}}};
  summary["design"] = {{{"phi_gain", 0.5},
                        {"formulation", "bounded-real"},
                        {"gamma", 1.1127354},
                        {"certified", true}}};
  OrderedJson groups = OrderedJson::array(), paired = OrderedJson::array();
  for (const TestCase& c : kCases) {
    for (const char* estimator : kEstimators)
      for (int state = 1; state <= 4; ++state)
        for (const char* metric : kMetrics) {
          OrderedJson g = {{"plant", c.plant},
                           {"scenario", c.scenario},
                           {"estimator", estimator},
                           {"state", state},
                           {"metric", metric}};
          g.update(describe(values(rows, c, estimator, state, metric)));
          groups.push_back(g);
        }
    for (int state = 1; state <= 4; ++state)
      for (const char* metric : kMetrics) {
        std::vector<double> d;
        std::size_t wins = 0;
        for (const MetricRow& h : rows)
          for (const MetricRow& e : rows)
            if (h.plant == c.plant && e.plant == c.plant && h.scenario == c.scenario &&
                e.scenario == c.scenario && h.trial == e.trial && h.state == state &&
                e.state == state && h.estimator == "hinf" && e.estimator == "ekf" &&
                std::isfinite(metric_of(h, metric)) && std::isfinite(metric_of(e, metric))) {
              d.push_back(metric_of(h, metric) - metric_of(e, metric));
              wins += std::string(metric) == "r2" ? d.back() > 0 : d.back() < 0;
            }
        const OrderedJson s = describe(d);
        paired.push_back(
            {{"plant", c.plant},
             {"scenario", c.scenario},
             {"state", state},
             {"metric", metric},
             {"n", d.size()},
             {"mean_diff", s["mean"]},
             {"ci95", s["ci95"]},
             {"win_rate", d.empty() ? OrderedJson() : OrderedJson(double(wins) / d.size())},
             // The report only prints p; distinct values per state make a mix-up visible.
             {"wilcoxon_p", 0.0123 / state},
             {"wilcoxon_exact", state % 2 == 1}});
      }
  }
  summary["groups"] = groups;
  summary["paired"] = paired;
  summary["failures"] = {
      {"failed_trials", 1},
      {"reasons",
       {{{"plant", "nlpv"},
         {"scenario", "paper-1"},
         {"reason", kFailureReason},
         {"count", 1},
         {"first_trial", 12}}}},
      {"diverged",
       {{{"plant", "nlpv"}, {"scenario", "paper-2"}, {"estimator", "ekf"}, {"diverged_trials", 1}},
        {{"plant", "multibody"},
         {"scenario", "paper-2"},
         {"estimator", "ekf"},
         {"diverged_trials", 1}}}}};
  return summary;
}

OrderedJson make_design() {
  OrderedJson L = OrderedJson::array();
  for (int i = 0; i < 2; ++i) {
    OrderedJson m = OrderedJson::array();
    for (int r = 0; r < 4; ++r) {
      OrderedJson row = OrderedJson::array();
      for (int k = 0; k < 4; ++k) row.push_back(10.0 * (i + 1) + r - 0.25 * k);
      m.push_back(row);
    }
    L.push_back(m);
  }
  return OrderedJson::array(
      {{{"formulation", "bounded-real"},
        {"gamma", 1.1127354},
        {"L", L},
        {"P", {{0.27, 0.06, 0, 0}, {0.06, 0.03, 0, 0}, {0, 0, 0.09, 0.01}, {0, 0, 0.01, 0.008}}},
        {"L_f", 1.289},
        {"L_phi", 0.09},
        {"certified", true},
        {"certificate",
         {{"feasible", true},
          {"max_eigenvalues", {-1.0011e-07, -0.0055077}},
          {"blocks",
           {{{"name", "bounded_real[0]"},
             {"size", 16},
             {"max_eigenvalue", -1.0011e-07},
             {"holds", true}},
            {{"name", "P_positive"},
             {"size", 4},
             {"max_eigenvalue", -0.0055077},
             {"holds", true}}}},
          {"min_eigenvalue_P", 0.0055077},
          {"required_margin", 1e-07},
          {"meets_required_margin", true}}},
        {"solver",
         {{"status", "optimal"},
          {"reason", "duality gap within tolerance"},
          {"iterations", 76},
          {"phase1_iterations", 21},
          {"seconds", 0.0929}}},
        {"phi_gain", 0.5}}});
}

vocabulary::EstimatorId estimator_id(const std::string& name) {
  return *vocabulary::find_estimator(name);
}

double json_value(const OrderedJson& value) {
  return value.is_number() ? value.get<double>() : kNaN;
}

/// The report's typed input from the test's rows.
std::vector<vocabulary::TrialRow> to_trial_rows(const std::vector<MetricRow>& rows) {
  std::vector<vocabulary::TrialRow> out;
  for (const MetricRow& r : rows) {
    vocabulary::TrialRow t;
    t.trial = r.trial;
    t.plant = r.plant;
    t.scenario = r.scenario;
    t.status = "ok";
    t.estimator = estimator_id(r.estimator);
    t.state = r.state;
    t.payload = r.payload;
    t.delta_a_norm = r.delta_a_norm;
    for (std::size_t m = 0; m < 6; ++m) t.values[m] = metric_of(r, kMetrics[m]);
    out.push_back(t);
  }
  return out;
}

/// The report's typed summary from the JSON summary the test computed independently.
vocabulary::CampaignSummary to_summary(const OrderedJson& j) {
  vocabulary::CampaignSummary s;
  const OrderedJson& c = j["campaign"];
  s.campaign.name = c["name"];
  s.campaign.seed = c["seed"];
  s.campaign.trials = c["trials"];
  s.campaign.first_trial = c["trial_range"][0];
  s.campaign.end_trial = c["trial_range"][1];
  s.campaign.trials_stored = c["trials_stored"];
  s.campaign.version = c["version"];
  s.campaign.started_at = c["started_at"];
  s.campaign.config_source = c["config_source"];
  s.campaign.config = c["config"];
  s.campaign.estimators = {vocabulary::EstimatorId::Hinf, vocabulary::EstimatorId::Ekf};
  for (const auto& d : j["design"])
    s.design.push_back({d["phi_gain"], d["formulation"], d["gamma"], d["certified"], "", ""});
  for (const auto& g : j["groups"]) {
    hinfmc::statistics::Summary st;
    st.n = g["n"];
    st.mean = json_value(g["mean"]);
    st.std = json_value(g["std"]);
    st.ci95 = json_value(g["ci95"]);
    st.min = json_value(g["min"]);
    st.p05 = json_value(g["p05"]);
    st.median = json_value(g["median"]);
    st.p95 = json_value(g["p95"]);
    st.max = json_value(g["max"]);
    s.groups.push_back({{g["plant"], g["scenario"]},
                        estimator_id(g["estimator"]),
                        g["state"],
                        *vocabulary::find_metric(g["metric"]),
                        st});
  }
  for (const auto& p : j["paired"]) {
    hinfmc::statistics::PairedComparison cmp;
    cmp.n = p["n"];
    cmp.mean_diff = json_value(p["mean_diff"]);
    cmp.ci95 = json_value(p["ci95"]);
    cmp.win_rate = json_value(p["win_rate"]);
    cmp.wilcoxon_p = json_value(p["wilcoxon_p"]);
    cmp.wilcoxon_exact = p["wilcoxon_exact"];
    s.paired.push_back({{p["plant"], p["scenario"]},
                        vocabulary::EstimatorId::Hinf,
                        vocabulary::EstimatorId::Ekf,
                        p["state"],
                        *vocabulary::find_metric(p["metric"]),
                        cmp});
  }
  const OrderedJson& f = j["failures"];
  s.failed_trials = f["failed_trials"];
  for (const auto& r : f["reasons"])
    s.failure_reasons.push_back(
        {{r["plant"], r["scenario"]}, r["reason"], r["count"], r["first_trial"]});
  for (const auto& d : f["diverged"])
    s.diverged.push_back(
        {{d["plant"], d["scenario"]}, estimator_id(d["estimator"]), d["diverged_trials"]});
  return s;
}

/// What the test generated and expects: the rows and the summary computed from them.
struct Expected {
  std::vector<MetricRow> rows;
  OrderedJson summary;
};

Expected make_expected() {
  Expected e;
  e.rows = make_rows();
  e.summary = make_summary(e.rows);
  return e;
}

ReportInput make_input(const Expected& expected) {
  ReportInput input;
  input.rows = to_trial_rows(expected.rows);
  input.summary = to_summary(expected.summary);
  input.design = make_design();
  input.title = "Synthetic <report> & test";
  vocabulary::RepresentativeTrial r;
  r.plant = "nlpv";
  r.scenario = "paper-1";
  r.trial = 3;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    vocabulary::SeriesRow row{};
    row[vocabulary::kSeriesTime] = t;
    for (int j = 0; j < 4; ++j) {
      const double x = std::sin(t + j);
      row[vocabulary::series_truth(j)] = x;
      row[vocabulary::series_estimate(vocabulary::EstimatorId::Hinf, j)] =
          x + 0.05 * std::cos(7 * t);
      row[vocabulary::series_estimate(vocabulary::EstimatorId::Ekf, j)] =
          x - 0.08 * std::sin(5 * t);
    }
    r.rows.push_back(row);
  }
  input.representative.push_back(r);
  // A representative trial without samples must not produce a figure.
  input.representative.push_back({"multibody", "paper-1", "full", 4, {}});
  return input;
}

/// Blocks of a gnuplot data file by their comment line (without "# ").
std::map<std::string, std::vector<std::vector<double>>> read_blocks(const fs::path& path) {
  std::map<std::string, std::vector<std::vector<double>>> blocks;
  std::istringstream in(read(path));
  std::string line, current;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      current = line.substr(2);
      blocks[current];
    } else if (!line.empty()) {
      std::istringstream fields(line);
      std::vector<double> row;
      for (std::string f; fields >> f;) row.push_back(std::strtod(f.c_str(), nullptr));
      blocks[current].push_back(row);
    }
  }
  return blocks;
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

std::string check_html(const fs::path& page) {
  return std::string("python3 ") + HINFMC_CHECK_HTML + " '" + page.string() + "'";
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      cells.push_back(cell.substr(cell.find_first_not_of(' ')));
      cells.back().erase(cells.back().find_last_not_of(' ') + 1);
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return cells;
}

/// The Markdown table row starting with `prefix` after the heading `heading`.
std::vector<std::string> markdown_row(const std::string& md, const std::string& heading,
                                      const std::string& prefix) {
  const auto start = md.find("\n### " + heading + "\n");
  if (start == std::string::npos) return {};
  const auto row = md.find("\n" + prefix, start);
  if (row == std::string::npos) return {};
  return split_cells(md.substr(row + 1, md.find('\n', row + 1) - row - 1));
}

const OrderedJson& group(const OrderedJson& summary, const TestCase& c, const std::string& est,
                         int state, const std::string& metric) {
  for (const auto& g : summary["groups"])
    if (g["plant"] == c.plant && g["scenario"] == c.scenario && g["estimator"] == est &&
        g["state"] == state && g["metric"] == metric)
      return g;
  throw std::runtime_error("no group");
}

class CampaignReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    expected_ = new Expected(make_expected());
    input_ = new ReportInput(make_input(*expected_));
    std::string pattern = (fs::temp_directory_path() / "hinfmc-report-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = new fs::path(pattern);
    hinfmc::reports::write_campaign_report(*input_, (*dir_ / "out").string());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete input_;
    delete expected_;
  }
  static fs::path out() { return *dir_ / "out"; }
  static Expected* expected_;
  static ReportInput* input_;
  static fs::path* dir_;
};
Expected* CampaignReport::expected_ = nullptr;
ReportInput* CampaignReport::input_ = nullptr;
fs::path* CampaignReport::dir_ = nullptr;

TEST_F(CampaignReport, WritesEveryFileWithItsFormat) {
  for (const char* name : {"report.md", "report.html", "tables.tex", "tables.csv"})
    EXPECT_GT(fs::file_size(out() / name), 0u) << name;
  auto expect_figure = [](const std::string& stem) {
    const std::string png = read(out() / "fig" / (stem + ".png"));
    const std::string svg = read(out() / "fig" / (stem + ".svg"));
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << stem;
    EXPECT_NE(svg.find("<svg"), std::string::npos) << stem;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << stem;
  };
  for (const TestCase& c : kCases)
    for (const char* kind : kKinds) {
      const std::string stem = std::string(kind) + "_" + c.key;
      expect_figure(stem);
      EXPECT_GT(fs::file_size(out() / "fig" / (stem + ".dat")), 0u) << stem;
    }
  expect_figure("series_nlpv_paper-1_full");
  EXPECT_TRUE(fs::exists(out() / "fig" / "series_nlpv_paper-1_full.csv"));
  for (const char* absent : {"series_nlpv_paper-2_full.svg", "series_multibody_paper-1_full.svg",
                             "series_multibody_paper-2_full.svg"})
    EXPECT_FALSE(fs::exists(out() / "fig" / absent)) << absent;
  for (const auto& entry : fs::directory_iterator(out()))
    EXPECT_NE(entry.path().filename().string().rfind(".report-staging", 0), 0u)
        << "staging directory left behind: " << entry.path();
}

TEST_F(CampaignReport, HtmlIsWellFormedSelfContainedAndEveryReferenceExists) {
  const auto [status, refs] = run(check_html(out() / "report.html"));
  ASSERT_EQ(status, 0) << "check_html.py rejected report.html";
  std::istringstream lines(refs);
  std::size_t svg_images = 0, references = 0;
  for (std::string ref; std::getline(lines, ref);) {
    ++references;
    svg_images += ref.size() > 4 && ref.compare(ref.size() - 4, 4, ".svg") == 0;
    ASSERT_TRUE(fs::exists(out() / ref)) << ref;
    EXPECT_GT(fs::file_size(out() / ref), 0u) << ref;
  }
  // The verdict and summary figures, 5 figures for each of 4 cases and one representative
  // trial, each an SVG linking a PNG.
  EXPECT_EQ(svg_images, 23u);
  EXPECT_EQ(references, 46u);
  const std::string html = read(out() / "report.html");
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);

  const std::string md = read(out() / "report.md");
  const std::regex image(R"(!\[[^\]]*\]\(([^)]+)\))");
  std::size_t md_images = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), image); it != std::sregex_iterator();
       ++it, ++md_images)
    EXPECT_GT(fs::file_size(out() / (*it)[1].str()), 0u) << (*it)[1];
  EXPECT_EQ(md_images, 23u);
}

TEST_F(CampaignReport, CsvCellsEqualTheSummaryExactly) {
  std::istringstream csv(read(out() / "tables.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "plant,scenario,measurement,estimator,state,metric,n,infinite,mean,ci95,std,min,p05,"
            "median,p95,max,win_rate,wilcoxon_p,wilcoxon_exact,holm_p");
  const OrderedJson& summary = expected_->summary;
  std::size_t group_rows = 0, paired_rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) f.push_back(field);
    if (line.back() == ',') f.push_back("");
    ASSERT_EQ(f.size(), 20u) << line;
    auto same = [](const std::string& field, const OrderedJson& value) {
      if (value.is_null()) return field.empty();
      return std::strtod(field.c_str(), nullptr) == value.get<double>();
    };
    const TestCase c{f[0], f[1], "", 0};
    EXPECT_EQ(f[2], "full");
    const int state = std::stoi(f[4]);
    if (f[3] == "hinf-ekf") {
      ++paired_rows;
      const OrderedJson* p = nullptr;
      for (const auto& entry : summary["paired"])
        if (entry["plant"] == f[0] && entry["scenario"] == f[1] && entry["state"] == state &&
            entry["metric"] == f[5])
          p = &entry;
      ASSERT_NE(p, nullptr) << line;
      EXPECT_EQ(std::stoll(f[6]), (*p)["n"].get<long long>()) << line;
      EXPECT_TRUE(same(f[8], (*p)["mean_diff"])) << line;
      EXPECT_TRUE(same(f[9], (*p)["ci95"])) << line;
      EXPECT_TRUE(same(f[16], (*p)["win_rate"])) << line;
      EXPECT_TRUE(same(f[17], (*p)["wilcoxon_p"])) << line;
      EXPECT_EQ(f[18], (*p)["wilcoxon_exact"].get<bool>() ? "true" : "false") << line;
    } else {
      ++group_rows;
      const OrderedJson& g = group(summary, c, f[3], state, f[5]);
      EXPECT_EQ(std::stoll(f[6]), g["n"].get<long long>()) << line;
      const char* keys[] = {"mean", "ci95", "std", "min", "p05", "median", "p95", "max"};
      for (int k = 0; k < 8; ++k)
        EXPECT_TRUE(same(f[8 + k], g[keys[k]])) << keys[k] << ": " << line;
    }
  }
  EXPECT_EQ(group_rows, summary["groups"].size());
  EXPECT_EQ(paired_rows, summary["paired"].size());
}

TEST_F(CampaignReport, MarkdownNumbersEqualTheSummary) {
  const std::string md = read(out() / "report.md");
  const OrderedJson& summary = expected_->summary;
  for (const TestCase& c : kCases)
    for (int state = 1; state <= 4; ++state) {
      const auto row = markdown_row(
          md, "Errors: " + c.plant + " plant, scenario " + c.scenario + ", full measurement",
          "| x" + std::to_string(state) + " | steady RMSE |");
      ASSERT_EQ(row.size(), 8u) << c.key << " x" << state;
      for (int e = 0; e < 2; ++e) {
        const OrderedJson& g = group(summary, c, kEstimators[e], state, "steady_rmse");
        EXPECT_EQ(row[2 + 3 * e], g["n"].dump());
        if (g["mean"].is_null()) {
          EXPECT_EQ(row[3 + 3 * e], "n/a");
          continue;
        }
        // "mean ± ci" with four significant digits: within half a unit of the 4th digit.
        const double mean = std::strtod(row[3 + 3 * e].c_str(), nullptr);
        EXPECT_NEAR(mean, g["mean"].get<double>(), 5e-4 * std::abs(g["mean"].get<double>()))
            << row[3 + 3 * e];
        const auto pm = row[3 + 3 * e].find("± ");
        ASSERT_NE(pm, std::string::npos);
        if (g["ci95"].is_null()) {
          EXPECT_EQ(row[3 + 3 * e].substr(pm + 3), "n/a");
        } else {
          const double ci = std::strtod(row[3 + 3 * e].c_str() + pm + 3, nullptr);
          EXPECT_NEAR(ci, g["ci95"].get<double>(), 5e-4 * g["ci95"].get<double>());
        }
        const double median = std::strtod(row[4 + 3 * e].c_str(), nullptr);
        EXPECT_NEAR(median, g["median"].get<double>(), 5e-4 * g["median"].get<double>());
      }
      const auto paired = markdown_row(
          md,
          "Paired H∞ vs EKF: " + c.plant + " plant, scenario " + c.scenario + ", full measurement",
          "| x" + std::to_string(state) + " | steady RMSE |");
      ASSERT_EQ(paired.size(), 8u);
      for (const auto& p : summary["paired"])
        if (p["plant"] == c.plant && p["scenario"] == c.scenario && p["state"] == state &&
            p["metric"] == "steady_rmse") {
          EXPECT_EQ(paired[2], p["n"].dump());
          char text[32];
          std::snprintf(text, sizeof text, "%.2g", p["wilcoxon_p"].get<double>());
          EXPECT_EQ(paired[5], text);
          EXPECT_EQ(paired[6], p["wilcoxon_exact"].get<bool>() ? "exact" : "normal approx.");
          if (!p["win_rate"].is_null()) {
            EXPECT_NEAR(std::strtod(paired[4].c_str(), nullptr), p["win_rate"].get<double>(), 5e-4);
          }
        }
    }
  // Settings and design come from the input too.
  EXPECT_NE(md.find("| Trials stored / total | 12 / 13 |"), std::string::npos);
  EXPECT_NE(md.find("| Finished | not finished |"), std::string::npos);
  EXPECT_NE(md.find("| arm.link\\_mass | \\[2.0,1.5\\] |"), std::string::npos);
  EXPECT_NE(md.find("| bounded\\_real\\[0\\] | 16 | -1.001e-07 | true |"), std::string::npos);
  EXPECT_NE(md.find("| row 2 | 21.00 | 20.75 | 20.50 | 20.25 |"), std::string::npos)
      << "L_2 row 2 of the design";
  EXPECT_NE(md.find("γ = 1.11274"), std::string::npos);
}

TEST_F(CampaignReport, LatexTablesUseBooktabsAndBalancedBraces) {
  const std::string tex = read(out() / "tables.tex");
  auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto at = tex.find(what); at != std::string::npos; at = tex.find(what, at + 1)) ++n;
    return n;
  };
  const std::size_t tables = 2 * kCases.size();  // errors and paired per case
  EXPECT_EQ(count("\\begin{table}"), tables);
  EXPECT_EQ(count("\\end{table}"), tables);
  EXPECT_EQ(count("\\toprule"), tables);
  EXPECT_EQ(count("\\midrule"), tables);
  EXPECT_EQ(count("\\bottomrule"), tables);
  int depth = 0;
  for (std::size_t i = 0; i < tex.size(); ++i) {
    if (tex[i] == '\\' && i + 1 < tex.size() && (tex[i + 1] == '{' || tex[i + 1] == '}')) {
      ++i;
      continue;
    }
    depth += tex[i] == '{';
    depth -= tex[i] == '}';
    ASSERT_GE(depth, 0) << "unbalanced '}' at offset " << i;
  }
  EXPECT_EQ(depth, 0);
  // "$$" would open display math; "x^{a}^{b}" is a double-superscript error.
  EXPECT_EQ(tex.find("$$"), std::string::npos);
  EXPECT_FALSE(std::regex_search(tex, std::regex(R"(\^\{[^{}]*\}\^)")));
  EXPECT_NE(tex.find("{}^{*}$"), std::string::npos) << "exact p-values are starred";
  std::istringstream lines(tex);
  for (std::string line; std::getline(lines, line);)
    EXPECT_EQ(std::count(line.begin(), line.end(), '$') % 2, 0) << line;
  // The x1 row of the first case in the paper's layout: RMSE H∞ first.
  const OrderedJson& g = group(expected_->summary, kCases[0], "hinf", 1, "steady_rmse");
  char cell[96];
  std::snprintf(cell, sizeof cell, "$x_1$ & $%#.4g \\pm %#.4g$", g["mean"].get<double>(),
                g["ci95"].get<double>());
  EXPECT_NE(tex.find(cell), std::string::npos) << cell;
}

TEST_F(CampaignReport, TextFromTheInputIsEscaped) {
  const std::string html = read(out() / "report.html");
  EXPECT_NE(html.find("Ipopt &lt;restoration&gt; &amp; &quot;failed&quot;"), std::string::npos);
  EXPECT_EQ(html.find("<restoration>"), std::string::npos);
  EXPECT_NE(html.find("<title>Synthetic &lt;report&gt; &amp; test</title>"), std::string::npos);
  EXPECT_EQ(html.find("<campaign>"), std::string::npos);
  const std::string md = read(out() / "report.md");
  EXPECT_NE(md.find("Ipopt \\<restoration\\> \\& \"failed\""), std::string::npos);
  EXPECT_EQ(hinfmc::reports::html_escape("<a href=\"x\">'&'</a>"),
            "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
}

TEST_F(CampaignReport, ConvergenceEndsAtTheSummaryMeanAndCi) {
  for (const TestCase& c : kCases) {
    const auto blocks = read_blocks(out() / "fig" / ("convergence_" + c.key + ".dat"));
    for (const char* estimator : kEstimators)
      for (int state = 1; state <= 4; ++state) {
        const OrderedJson& g = group(expected_->summary, c, estimator, state, "steady_rmse");
        const std::string name = std::string(estimator) + " x" + std::to_string(state);
        const auto means = blocks.find(name + " trials running_mean");
        if (g["n"] == 0) {
          EXPECT_EQ(means, blocks.end()) << name;
          continue;
        }
        ASSERT_NE(means, blocks.end()) << c.key << " " << name;
        ASSERT_EQ(means->second.size(), g["n"].get<std::size_t>());
        EXPECT_NEAR(means->second.back()[1], g["mean"].get<double>(), 1e-12);
        const auto band = blocks.find(name + " trials mean-ci95 mean+ci95");
        if (g["ci95"].is_null()) {
          EXPECT_EQ(band, blocks.end());
          continue;
        }
        ASSERT_NE(band, blocks.end());
        const auto& last = band->second.back();
        EXPECT_NEAR(0.5 * (last[2] - last[1]), g["ci95"].get<double>(), 1e-12);
      }
  }
}

TEST_F(CampaignReport, BinnedMediansAndHistogramsAgreeWithTheRows) {
  const TestCase& c = kCases[1];  // nlpv paper-2: has the one NaN row
  const auto robust = read_blocks(out() / "fig" / ("robust_payload_" + c.key + ".dat"));
  double lo = 1e300, hi = -1e300;
  for (int t = 0; t < c.trials; ++t) {
    lo = std::min(lo, payload_of(t));
    hi = std::max(hi, payload_of(t));
  }
  const double width = (hi - lo) / 10;
  for (const char* estimator : kEstimators)
    for (int state = 1; state <= 4; ++state) {
      std::map<int, std::vector<double>> bins;
      for (const MetricRow& r : expected_->rows)
        if (r.plant == c.plant && r.scenario == c.scenario && r.estimator == estimator &&
            r.state == state && std::isfinite(r.rmse))
          bins[std::min(9, static_cast<int>((r.payload - lo) / width))].push_back(r.rmse);
      const auto block = robust.find(std::string(estimator) + " x" + std::to_string(state) +
                                     " binned median: bin_centre median");
      ASSERT_NE(block, robust.end());
      ASSERT_EQ(block->second.size(), bins.size());
      std::size_t i = 0;
      for (auto& [bin, v] : bins) {
        std::sort(v.begin(), v.end());
        const double median =
            v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
        EXPECT_NEAR(block->second[i][0], lo + (bin + 0.5) * width, 1e-12);
        EXPECT_NEAR(block->second[i][1], median, 1e-15);
        ++i;
      }
    }
  const auto hist = read_blocks(out() / "fig" / ("hist_diff_hinf-ekf_" + c.key + ".dat"));
  for (int state = 1; state <= 4; ++state) {
    const auto block = hist.find("x" + std::to_string(state) + " bin_centre count width");
    ASSERT_NE(block, hist.end());
    double total = 0;
    for (const auto& row : block->second) total += row[1];
    EXPECT_EQ(total, state == 3 ? 11 : 12) << "x" << state;
  }
}

TEST(FigureThinning, AtMostTheCapIsDrawnEvenlyInTrialOrderEndingAtTheLastTrial) {
  using hinfmc::reports::detail::drawn_stride;
  using hinfmc::reports::detail::every_kth;
  using hinfmc::reports::detail::kMaxDrawnTrials;
  for (std::size_t n : {std::size_t{1}, kMaxDrawnTrials, kMaxDrawnTrials + 1, std::size_t{2500},
                        std::size_t{3000}, std::size_t{100000}}) {
    std::vector<std::vector<double>> rows;
    for (std::size_t i = 0; i < n; ++i) rows.push_back({static_cast<double>(i)});
    const std::size_t k = drawn_stride(n);
    const auto kept = every_kth(rows, k);
    EXPECT_EQ(k == 1, n <= kMaxDrawnTrials) << n;
    // ⌈n/k⌉ rows on the grid 0, k, 2k, … plus the last when the grid misses it.
    const std::size_t expected = (n + k - 1) / k + ((n - 1) % k != 0);
    ASSERT_EQ(kept.size(), expected) << n;
    EXPECT_LE(kept.size(), kMaxDrawnTrials) << n;
    EXPECT_EQ(kept.back()[0], static_cast<double>(n - 1)) << n;
    for (std::size_t i = 0; i + 1 < kept.size(); ++i)
      EXPECT_EQ(kept[i][0], static_cast<double>(i * k)) << n;
  }
}

// The checker itself, on pages with one defect each: it needs no report, so it is not part
// of the fixture (each ctest process would otherwise draw the report again).
TEST(HtmlChecker, RejectsBrokenPages) {
  std::string pattern = (fs::temp_directory_path() / "hinfmc-html-XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  const std::string head =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>t</title>\n"
      "</head>\n<body>\n";
  const std::vector<std::string> broken = {
      head + "<p><b>misnested</p></b>\n</body>\n</html>\n",
      head + "<p>unclosed\n</body>\n</html>\n",
      head + "<p>bare & ampersand</p>\n</body>\n</html>\n",
      head + "<img src=\"https://example.org/x.png\" alt=\"x\">\n</body>\n</html>\n",
      head + "<table><tr><td>1</td></tr></table>\n</body>\n</html>\n",
      "<html lang=\"en\"><head><meta "
      "charset=\"utf-8\"><title>t</title></head><body></body></html>"};
  for (std::size_t i = 0; i < broken.size(); ++i) {
    const fs::path page = dir / ("broken" + std::to_string(i) + ".html");
    std::ofstream(page) << broken[i];
    EXPECT_EQ(run(check_html(page) + " 2>/dev/null").first, 1) << broken[i];
  }
  const fs::path good = dir / "good.html";
  std::ofstream(good) << head << "<p>a &amp; b</p>\n</body>\n</html>\n";
  EXPECT_EQ(run(check_html(good)).first, 0);
  fs::remove_all(dir);
}

TEST(CampaignReportFailure, AFailedRunLeavesThePreviousReportWhole) {
  std::string pattern = (fs::temp_directory_path() / "hinfmc-report-fail-XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  ReportInput small = make_input(make_expected());
  small.rows.erase(std::remove_if(small.rows.begin(), small.rows.end(),
                                  [](const vocabulary::TrialRow& r) {
                                    return r.plant != "multibody" || r.scenario != "paper-2";
                                  }),
                   small.rows.end());
  small.representative.clear();
  hinfmc::reports::write_campaign_report(small, dir.string());
  const std::string md = read(dir / "report.md"), html = read(dir / "report.html");
  ASSERT_FALSE(md.empty());

  // Without gnuplot on the PATH the first figure fails.
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir / "no-such-dir").c_str(), 1);
  small.title = "a different title";
  EXPECT_THROW(hinfmc::reports::write_campaign_report(small, dir.string()), std::runtime_error);
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(read(dir / "report.md"), md);
  EXPECT_EQ(read(dir / "report.html"), html);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_NE(entry.path().filename().string().rfind(".report-staging", 0), 0u) << entry.path();

  // A report directory that cannot exist is refused with an error naming it.
  std::ofstream(dir / "a-file") << "x";
  try {
    hinfmc::reports::write_campaign_report(small, (dir / "a-file" / "report").string());
    ADD_FAILURE() << "writing under a regular file succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a-file"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
