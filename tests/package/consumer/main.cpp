// The package consumer: a few public APIs of every layer through the installed headers and
// static libraries. Exits nonzero on the first mismatch (run by ctest as package.consumer).
#include <cmath>
#include <cstdio>
#include <hinfmc/config/config.hpp>
#include <hinfmc/config/scenario.hpp>
#include <hinfmc/model/design.hpp>
#include <hinfmc/reports/document.hpp>
#include <hinfmc/sim/arm.hpp>
#include <hinfmc/statistics/statistics.hpp>
#include <hinfmc/study/version.hpp>
#include <hinfmc/vocabulary/campaign_summary.hpp>
#include <string>
#include <vector>

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what.c_str());
  if (!ok) ++failures;
}

}  // namespace

int main() {
  using namespace hinfmc;

  // statistics: summarize against hand values (mean 3, median 3, min 1, max 6).
  const statistics::Summary summary = statistics::summarize({1.0, 2.0, 3.0, 3.0, 6.0, 3.0});
  check(summary.n == 6, "statistics::summarize n == 6");
  check(std::abs(summary.mean - 3.0) < 1e-12, "statistics::summarize mean == 3");
  check(summary.median == 3.0 && summary.min == 1.0 && summary.max == 6.0,
        "statistics::summarize median, min, max");

  // vocabulary: a typed campaign summary and its summary.json form.
  vocabulary::CampaignSummary campaign;
  campaign.campaign.name = "consumer";
  campaign.campaign.seed = 7;
  campaign.campaign.trials = 6;
  campaign.campaign.estimators = vocabulary::all_estimators();
  vocabulary::GroupCell cell;
  cell.where = {"nlpv", "paper-1"};
  cell.estimator = vocabulary::EstimatorId::Hinf;
  cell.metric = vocabulary::MetricId::Rmse;
  cell.stats = summary;
  campaign.groups.push_back(cell);
  const vocabulary::OrderedJson json = vocabulary::to_json(campaign);
  std::printf("%s\n", json.dump(2).c_str());
  check(json.at("campaign").at("name") == "consumer", "vocabulary::to_json campaign name");
  check(json.at("groups").size() == 1 && json.at("groups")[0].at("mean") == 3.0,
        "vocabulary::to_json group mean");

  // reports: plain text escaped for HTML.
  check(reports::html_escape("<a & b>") == "&lt;a &amp; b&gt;", "reports::html_escape");

  // study (generated header): the installed version is the package's.
  check(std::string(study::kVersion) == HINFMC_PACKAGE_VERSION, "study::kVersion");

  // sim (Simbody inside): hanging straight down needs no torque.
  sim::Arm arm;
  check(arm.gravity_compensating_torque(sim::Vector2d::Zero()).norm() < 1e-9,
        "sim::Arm gravity torque at rest");

  // study + synthesis (Ipopt inside): the built-in configuration's certified observer.
  const study::Config config = study::default_config();
  const study::DesignedObserver observer = study::design_observer(
      config, config.synthesis.measurement, study::paper_scenario(1).phi_gain);
  std::printf("design: gamma = %.6g\n", observer.gamma);
  check(std::isfinite(observer.gamma) && observer.gamma > 0, "study::design_observer gamma");

  std::printf("%s\n", failures == 0 ? "consumer: all checks passed" : "consumer: FAILED");
  return failures == 0 ? 0 : 1;
}
