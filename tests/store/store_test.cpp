// The results store in process, against hand-made trial records and computations made here
// from them: what the writer stores the reader gives back bit for bit (rows, metric values,
// series) in the documented order; the summary's cells are the statistics of the values
// written (n, mean, standard deviation, min, max, median; the paired mean difference and win
// rate of the per-trial differences; divergence and failure counts); two shards merged hold
// exactly the rows of the same trials written to one database, and a merge that would not
// cover the campaign once is refused with nothing written.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iterator>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/store/integrity.hpp"
#include "hinfmc/store/result_database.hpp"
#include "hinfmc/store/result_reader.hpp"
#include "hinfmc/store/result_store.hpp"
#include "hinfmc/store/shard_merge.hpp"
#include "hinfmc/store/summarize.hpp"
#include "tests/support/cli_runner.hpp"

namespace hinfmc::study {
namespace {

using vocabulary::Case;
using vocabulary::EstimatorId;
using vocabulary::MetricId;
using vocabulary::TrialRow;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The campaign's estimators, in its order (the first is compared with the others).
const std::vector<EstimatorId> kEstimators = {EstimatorId::Hinf, EstimatorId::Ekf,
                                              EstimatorId::Direct};
const char* const kConfigJson = R"({"campaign": {"estimators": ["hinf", "ekf", "direct"]}})";

/// The cases every trial index is written for, deliberately not in the stored order.
const std::vector<Case> kWrittenCases = {{"nlpv", "paper-2", "angles"},
                                         {"multibody", "paper-1", "full"},
                                         {"nlpv", "paper-1", "full"},
                                         {"nlpv", "paper-2", "full"}};

/// Doubles with all 52 mantissa bits random, of either sign, over 2⁻⁴..2⁵ in magnitude: a
/// value that survives the store survives bit for bit, not to a printed precision.
class ValueSource {
 public:
  explicit ValueSource(std::uint64_t seed) : bits_(seed) {}
  double magnitude() {
    const double mantissa = std::ldexp(static_cast<double>(bits_() >> 12), -52);  // [0, 1)
    return std::ldexp(1.0 + mantissa, static_cast<int>(bits_() % 9) - 4);
  }
  double value() { return (bits_() & 1) ? -magnitude() : magnitude(); }
  /// True with probability 1 / n.
  bool one_in(std::uint64_t n) { return bits_() % n == 0; }

 private:
  std::mt19937_64 bits_;
};

/// The record of trial `trial` on `where`: failed now and then; otherwise an outcome per
/// estimator, some diverged (every metric undefined, as the trial leaves them), some
/// convergence times "never" (+∞), some R² undefined; series rows for trial 0.
TrialRecord make_record(std::int64_t trial, const Case& where, ValueSource& values) {
  TrialRecord r;
  r.trial = trial;
  r.plant = where.plant;
  r.scenario = where.scenario;
  r.measurement = where.measurement;
  r.sweep_point = where.sweep_point;
  r.wall_seconds = values.magnitude();
  if (values.one_in(9)) {
    r.failed = true;
    r.reason = "the true state left |x_j| <= 1000";
    return r;
  }
  r.result.payload = values.magnitude();
  r.result.delta_a_norm = values.magnitude();
  r.result.uncertainty_norm = values.magnitude();
  r.result.covered = values.one_in(2);
  r.result.l2_gain = values.one_in(4) ? kNaN : values.magnitude();
  for (EstimatorId estimator : kEstimators) {
    EstimatorOutcome o;
    o.estimator = estimator;
    if (values.one_in(7)) {
      o.diverged = true;
      o.diverged_at = values.magnitude();
      o.metrics.invalidate();
    } else {
      for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
        for (double& v : o.metrics[m.id])
          v = m.id == MetricId::R2 ? values.value() : values.magnitude();
      for (double& v : o.metrics[MetricId::ConvergenceTime])
        if (values.one_in(5)) v = kInf;
      for (double& v : o.metrics[MetricId::R2])
        if (values.one_in(8)) v = kNaN;
    }
    r.result.outcomes.push_back(o);
  }
  if (trial == 0)
    for (int k = 0; k < 3; ++k) {
      vocabulary::SeriesRow row{};
      for (double& v : row) v = values.value();
      row[2] = k == 1 ? kNaN : row[2];
      r.series.push_back(row);
    }
  return r;
}

/// Every case of each trial index in `trials`, in the order given.
std::vector<TrialRecord> make_records(const std::vector<std::int64_t>& trials) {
  std::vector<TrialRecord> records;
  for (std::int64_t trial : trials)
    for (const Case& where : kWrittenCases) {
      // Each record from its own seed, so a record does not depend on which others are made.
      ValueSource values(1000003 * static_cast<std::uint64_t>(trial) +
                         std::hash<std::string>{}(where.label()));
      records.push_back(make_record(trial, where, values));
    }
  return records;
}

CampaignRecord campaign_record(std::int64_t trials, std::int64_t first, std::int64_t end) {
  CampaignRecord c;
  c.name = "store-test";
  c.seed = 20261219;
  c.trials = trials;
  c.first_trial = first;
  c.end_trial = end;
  c.config_json = kConfigJson;
  c.config_source = "built-in default";
  c.version = "test";
  c.started_at = "2026-12-19T10:00:00Z";
  return c;
}

/// Writes `blocks` (each one write_block) into a new DIR/results.sqlite, finished at
/// `finished_at` unless it is empty.
void write_store(const std::filesystem::path& dir, const CampaignRecord& campaign,
                 const std::vector<std::vector<TrialRecord>>& blocks,
                 const std::string& finished_at) {
  std::filesystem::create_directories(dir);
  ResultStore store = ResultStore::create(results_database_path(dir.string()), campaign);
  for (const std::vector<TrialRecord>& block : blocks) store.write_block(block);
  if (!finished_at.empty()) store.set_finished(finished_at);
}

bool same_bits(double a, double b) {
  // NaN is stored as NULL: any NaN stands for "undefined", read back as the quiet NaN.
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, sizeof a) == 0;
}

std::string estimator_name(const TrialRow& row) {
  return row.estimator ? vocabulary::info(*row.estimator).name : "";
}

/// The rows the reader should give for `records`, derived here: a failed trial is one row
/// without an estimator, any other one row per estimator and state; in the documented
/// order (trial, plant, scenario, measurement, estimator name, state).
std::vector<TrialRow> expected_rows(const std::vector<TrialRecord>& records) {
  std::vector<TrialRow> rows;
  for (const TrialRecord& r : records) {
    TrialRow base;
    base.trial = r.trial;
    base.plant = r.plant;
    base.scenario = r.scenario;
    base.measurement = r.measurement;
    base.sweep_point = r.sweep_point;
    if (r.failed) {
      base.status = "failed";
      base.payload = base.delta_a_norm = base.uncertainty_norm = base.l2_gain = kNaN;
      base.values.fill(kNaN);
      base.diverged_at = kNaN;
      rows.push_back(base);
      continue;
    }
    base.status = "ok";
    base.payload = r.result.payload;
    base.delta_a_norm = r.result.delta_a_norm;
    base.uncertainty_norm = r.result.uncertainty_norm;
    base.covered = r.result.covered;
    base.l2_gain = r.result.l2_gain;
    for (const EstimatorOutcome& o : r.result.outcomes)
      for (int j = 0; j < sim::kStates; ++j) {
        TrialRow row = base;
        row.estimator = o.estimator;
        row.state = j + 1;
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
          row.values[vocabulary::index_of(m.id)] = o.metrics[m.id][static_cast<std::size_t>(j)];
        row.diverged = o.diverged;
        row.diverged_at = o.diverged ? o.diverged_at : kNaN;
        rows.push_back(row);
      }
  }
  auto key = [](const TrialRow& row) {
    return std::make_tuple(row.sweep_point, row.trial, row.plant, row.scenario, row.measurement,
                           estimator_name(row), row.state);
  };
  std::stable_sort(rows.begin(), rows.end(),
                   [&](const TrialRow& a, const TrialRow& b) { return key(a) < key(b); });
  return rows;
}

/// "" when `a` and `b` agree in every field, every double bit for bit; else what differs.
std::string row_difference(const TrialRow& a, const TrialRow& b) {
  std::string diff;
  auto field = [&](const char* name, bool same) {
    if (!same) diff += std::string(diff.empty() ? "" : ", ") + name;
  };
  field("trial", a.trial == b.trial);
  field("plant", a.plant == b.plant);
  field("scenario", a.scenario == b.scenario);
  field("measurement", a.measurement == b.measurement);
  field("sweep_point", a.sweep_point == b.sweep_point);
  field("status", a.status == b.status);
  field("payload", same_bits(a.payload, b.payload));
  field("delta_a_norm", same_bits(a.delta_a_norm, b.delta_a_norm));
  field("uncertainty_norm", same_bits(a.uncertainty_norm, b.uncertainty_norm));
  field("covered", a.covered == b.covered);
  field("l2_gain", same_bits(a.l2_gain, b.l2_gain));
  field("estimator", a.estimator == b.estimator);
  field("state", a.state == b.state);
  for (const vocabulary::MetricInfo& m : vocabulary::kMetrics)
    field(m.name, same_bits(a.value(m.id), b.value(m.id)));
  field("diverged", a.diverged == b.diverged);
  field("diverged_at", same_bits(a.diverged_at, b.diverged_at));
  return diff;
}

void expect_same_rows(const std::vector<TrialRow>& actual, const std::vector<TrialRow>& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < actual.size(); ++i)
    EXPECT_EQ(row_difference(actual[i], expected[i]), "")
        << "row " << i << ": " << expected[i].label();
}

/// One metric of one estimator and state on `where`, per trial in trial order (NaN where
/// undefined or failed): what the records hold, read without the store.
std::vector<double> written_values(const std::vector<TrialRecord>& records, const Case& where,
                                   EstimatorId estimator, int state, MetricId metric) {
  std::vector<std::pair<std::int64_t, double>> by_trial;
  for (const TrialRecord& r : records) {
    if (r.plant != where.plant || r.scenario != where.scenario ||
        r.measurement != where.measurement || r.sweep_point != where.sweep_point)
      continue;
    const EstimatorOutcome* o = r.failed ? nullptr : r.result.outcome(estimator);
    by_trial.emplace_back(r.trial,
                          o ? o->metrics[metric][static_cast<std::size_t>(state - 1)] : kNaN);
  }
  std::sort(by_trial.begin(), by_trial.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> values;
  for (const auto& entry : by_trial) values.push_back(entry.second);
  return values;
}

std::vector<double> defined(const std::vector<double>& values) {
  std::vector<double> kept;
  std::copy_if(values.begin(), values.end(), std::back_inserter(kept),
               [](double v) { return !std::isnan(v); });
  return kept;
}

/// The trial indices written, out of order, in three blocks; the first two leave gaps the
/// third fills (a finished campaign holds every one of its trials: store/integrity.hpp).
const std::vector<std::int64_t> kFirstBlock = {9, 0, 4, 1};
const std::vector<std::int64_t> kSecondBlock = {2, 12, 5, 7, 10, 11, 3};
const std::vector<std::int64_t> kThirdBlock = {8, 6};

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = hinfmc::testing::scratch_directory("store");
    first_ = make_records(kFirstBlock);
    second_ = make_records(kSecondBlock);
    third_ = make_records(kThirdBlock);
    all_ = first_;
    all_.insert(all_.end(), second_.begin(), second_.end());
    all_.insert(all_.end(), third_.begin(), third_.end());
    write_store(dir_ / "campaign", campaign_record(13, 0, 13), {first_, second_, third_},
                "2026-12-19T11:00:00Z");
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }
  ResultReader reader() const { return ResultReader::open_directory((dir_ / "campaign").string()); }

  std::filesystem::path dir_;
  std::vector<TrialRecord> first_, second_, third_, all_;
};

TEST_F(StoreTest, RecordsReadBackBitForBitInTheDocumentedOrder) {
  const ResultReader results = reader();
  const std::vector<TrialRow> expected = expected_rows(all_);
  // The records must exercise what the store has to keep apart: failures, divergence,
  // undefined values and +∞.
  const auto count = [&](auto predicate) {
    return std::count_if(expected.begin(), expected.end(), predicate);
  };
  ASSERT_GT(count([](const TrialRow& r) { return r.status == "failed"; }), 0);
  ASSERT_GT(count([](const TrialRow& r) { return r.diverged == 1; }), 0);
  ASSERT_GT(
      count([](const TrialRow& r) { return std::isnan(r.value(MetricId::R2)) && !r.diverged; }), 0);
  ASSERT_GT(count([](const TrialRow& r) { return std::isinf(r.value(MetricId::ConvergenceTime)); }),
            0);
  expect_same_rows(results.export_rows(), expected);

  // metric_rows(end) and trial_metric_rows(t) are the same rows, restricted and without the
  // failed trials.
  std::vector<TrialRow> below_five, of_four;
  for (const TrialRow& row : expected) {
    if (row.status == "failed") continue;
    if (row.trial < 5) below_five.push_back(row);
    if (row.trial == 4) of_four.push_back(row);
  }
  expect_same_rows(results.metric_rows(5), below_five);
  expect_same_rows(results.trial_metric_rows(4), of_four);

  // metric_values: the defined values of one cell in trial order, bit for bit.
  for (const Case& where : kWrittenCases)
    for (EstimatorId e : kEstimators)
      for (int state = 1; state <= sim::kStates; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
          const std::vector<double> want = defined(written_values(all_, where, e, state, m.id));
          const std::vector<double> got = results.metric_values(where, e, state, m.id);
          ASSERT_EQ(got.size(), want.size()) << where.label() << " " << m.name;
          for (std::size_t i = 0; i < got.size(); ++i)
            EXPECT_TRUE(same_bits(got[i], want[i])) << where.label() << " " << m.name << " " << i;
        }

  // The representative series: trial 0's rows of each case, in k order, bit for bit.
  const std::vector<vocabulary::RepresentativeTrial> series = results.representative_series();
  std::size_t with_series = 0;
  for (const TrialRecord& r : all_) {
    if (r.series.empty()) continue;
    ++with_series;
    const auto stored = std::find_if(series.begin(), series.end(), [&](const auto& s) {
      return s.plant == r.plant && s.scenario == r.scenario && s.measurement == r.measurement;
    });
    ASSERT_NE(stored, series.end()) << r.plant << "/" << r.scenario << "/" << r.measurement;
    EXPECT_EQ(stored->trial, r.trial);
    ASSERT_EQ(stored->rows.size(), r.series.size());
    for (std::size_t k = 0; k < r.series.size(); ++k)
      for (std::size_t c = 0; c < vocabulary::kSeriesWidth; ++c)
        EXPECT_TRUE(same_bits(stored->rows[k][c], r.series[k][c])) << "k " << k << " column " << c;
  }
  EXPECT_EQ(series.size(), with_series);
  EXPECT_GT(with_series, 0u);
}

// A database written before the last estimators joined the vocabulary holds fewer series
// columns (a leading part of today's). It stays readable: its rows read back bit for bit, the
// columns it never had as NaN; and a merge refuses to mix it with today's.
TEST_F(StoreTest, AnEarlierBuildsNarrowerSeriesTableReadsBackWithTheMissingColumnsNaN) {
  const std::string path = results_database_path((dir_ / "campaign").string());
  const std::vector<std::string>& columns = vocabulary::series_columns();
  const std::size_t dropped = 2 * vocabulary::kSeriesStates;  // the two newest estimators'
  {
    // Make it what an earlier build wrote: the trailing columns gone, checksums over the rest.
    Database db(path, SQLITE_OPEN_READWRITE);
    db.exec("BEGIN");
    for (std::size_t c = columns.size() - dropped; c < columns.size(); ++c)
      db.exec("ALTER TABLE series DROP COLUMN " + columns[c]);
    db.exec("DELETE FROM trial_checksums");
    std::vector<std::int64_t> trials, with_series;
    for (const TrialRecord& r : all_) {
      trials.push_back(r.trial);
      if (!r.series.empty()) with_series.push_back(r.trial);
    }
    std::sort(trials.begin(), trials.end());
    trials.erase(std::unique(trials.begin(), trials.end()), trials.end());
    record_trial_checksums(db, trials, with_series);
    db.exec("COMMIT");
    EXPECT_EQ(stored_series_width(db), vocabulary::kSeriesWidth - dropped);
  }
  const ResultReader results = reader();
  const std::vector<vocabulary::RepresentativeTrial> series = results.representative_series();
  std::size_t compared = 0;
  for (const TrialRecord& r : all_) {
    if (r.series.empty()) continue;
    const auto stored = std::find_if(series.begin(), series.end(), [&](const auto& s) {
      return s.plant == r.plant && s.scenario == r.scenario && s.measurement == r.measurement;
    });
    ASSERT_NE(stored, series.end());
    ASSERT_EQ(stored->rows.size(), r.series.size());
    for (std::size_t k = 0; k < r.series.size(); ++k)
      for (std::size_t c = 0; c < vocabulary::kSeriesWidth; ++c) {
        if (c < vocabulary::kSeriesWidth - dropped) {
          EXPECT_TRUE(same_bits(stored->rows[k][c], r.series[k][c])) << "k " << k << " c " << c;
        } else {
          EXPECT_TRUE(std::isnan(stored->rows[k][c])) << "k " << k << " c " << c;
        }
        ++compared;
      }
  }
  EXPECT_GT(compared, 0u);
  expect_same_rows(results.export_rows(), expected_rows(all_));
}

TEST_F(StoreTest, CasesTrialsAndCampaignAreWhatWasWritten) {
  const ResultReader results = reader();
  // cases(): ordered by plant, then scenario, then C = I ("full") before "angles".
  std::vector<Case> want = kWrittenCases;
  std::sort(want.begin(), want.end(), [](const Case& a, const Case& b) {
    return std::make_tuple(a.plant, a.scenario, a.measurement != "full") <
           std::make_tuple(b.plant, b.scenario, b.measurement != "full");
  });
  const std::vector<Case> got = results.cases();
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].label(), want[i].label()) << i;

  // completed_trials(): exactly the indices written, with their gaps (6 and 8) in an
  // unfinished campaign of the first two blocks.
  write_store(dir_ / "unfinished", campaign_record(13, 0, 13), {first_, second_}, "");
  const ResultReader unfinished = ResultReader::open_directory((dir_ / "unfinished").string());
  std::vector<std::int64_t> indices = kFirstBlock;
  indices.insert(indices.end(), kSecondBlock.begin(), kSecondBlock.end());
  const TrialRanges done = unfinished.completed_trials();
  EXPECT_TRUE(done == TrialRanges::of(indices));
  std::sort(indices.begin(), indices.end());
  EXPECT_EQ(done.indices(), indices);
  EXPECT_FALSE(done.contains(6));
  EXPECT_EQ(unfinished.trials_stored(), static_cast<std::int64_t>(indices.size()));
  EXPECT_EQ(results.trials_stored(), 13);
  EXPECT_EQ(results.completed_trials().indices().size(), 13u);
  const auto failed =
      std::count_if(all_.begin(), all_.end(), [](const TrialRecord& r) { return r.failed; });
  ASSERT_GT(failed, 0);
  EXPECT_EQ(results.failed_trials(), failed);

  const CampaignRecord campaign = results.campaign();
  EXPECT_EQ(campaign.name, "store-test");
  EXPECT_EQ(campaign.seed, 20261219u);
  EXPECT_EQ(campaign.trials, 13);
  EXPECT_EQ(campaign.config_json, kConfigJson);
  EXPECT_EQ(campaign.finished_at, "2026-12-19T11:00:00Z");
  EXPECT_EQ(results.estimators(), kEstimators);
}

TEST_F(StoreTest, SummaryCellsAreTheStatisticsOfTheValuesWritten) {
  const vocabulary::CampaignSummary summary = summarize_campaign(reader());
  const std::size_t cells =
      kWrittenCases.size() * kEstimators.size() * sim::kStates * vocabulary::kMetricCount;
  ASSERT_EQ(summary.groups.size(), cells);
  int checked_medians = 0;
  for (const Case& where : kWrittenCases)
    for (EstimatorId e : kEstimators)
      for (int state = 1; state <= sim::kStates; ++state)
        for (const vocabulary::MetricInfo& m : vocabulary::kMetrics) {
          const std::string label = where.label() + " " + vocabulary::info(e).name + " x" +
                                    std::to_string(state) + " " + m.name;
          const vocabulary::GroupCell* cell = summary.group(where, e, state, m.id);
          ASSERT_NE(cell, nullptr) << label;
          std::vector<double> finite = defined(written_values(all_, where, e, state, m.id));
          const auto infinite =
              std::count_if(finite.begin(), finite.end(), [](double v) { return std::isinf(v); });
          finite.erase(
              std::remove_if(finite.begin(), finite.end(), [](double v) { return std::isinf(v); }),
              finite.end());
          EXPECT_EQ(cell->infinite, infinite) << label;
          const auto n = static_cast<std::int64_t>(finite.size());
          ASSERT_EQ(cell->stats.n, n) << label;
          ASSERT_GE(n, 2) << label;  // the records give every cell a spread
          const double scale =
              std::abs(*std::max_element(finite.begin(), finite.end(), [](double a, double b) {
                return std::abs(a) < std::abs(b);
              }));
          const double mean =
              std::accumulate(finite.begin(), finite.end(), 0.0) / static_cast<double>(n);
          EXPECT_NEAR(cell->stats.mean, mean, 1e-14 * scale) << label;
          double squares = 0;
          for (double v : finite) squares += (v - mean) * (v - mean);
          EXPECT_NEAR(cell->stats.std, std::sqrt(squares / static_cast<double>(n - 1)),
                      1e-13 * scale)
              << label;
          EXPECT_EQ(cell->stats.min, *std::min_element(finite.begin(), finite.end())) << label;
          EXPECT_EQ(cell->stats.max, *std::max_element(finite.begin(), finite.end())) << label;
          // The median: the middle order statistic, or the midpoint of the two middle ones.
          std::vector<double> v = finite;
          const auto middle = v.begin() + n / 2;
          std::nth_element(v.begin(), middle, v.end());
          double median = *middle;
          if (n % 2 == 0) median = 0.5 * (median + *std::max_element(v.begin(), middle));
          EXPECT_NEAR(cell->stats.median, median,
                      4 * std::numeric_limits<double>::epsilon() * scale)
              << label;
          ++checked_medians;
        }
  EXPECT_EQ(checked_medians, static_cast<int>(cells));

  // Paired cells: a − b over the trials where both are defined, from the records.
  ASSERT_FALSE(summary.paired.empty());
  for (const vocabulary::PairedCell& cell : summary.paired) {
    const std::string label = cell.where.label() + " " + vocabulary::info(cell.estimator).name +
                              " - " + vocabulary::info(cell.reference).name + " x" +
                              std::to_string(cell.state) + " " + vocabulary::info(cell.metric).name;
    EXPECT_NE(cell.estimator, cell.reference) << label;
    const std::vector<double> a =
        written_values(all_, cell.where, cell.estimator, cell.state, cell.metric);
    const std::vector<double> b =
        written_values(all_, cell.where, cell.reference, cell.state, cell.metric);
    ASSERT_EQ(a.size(), b.size());
    std::vector<double> d;
    double wins = 0;
    const bool lower = vocabulary::info(cell.metric).better == statistics::Better::Lower;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (std::isnan(a[i]) || std::isnan(b[i])) continue;
      d.push_back(a[i] - b[i]);
      wins += a[i] == b[i] ? 0.5 : ((a[i] < b[i]) == lower ? 1.0 : 0.0);
    }
    ASSERT_EQ(cell.comparison.n, static_cast<std::int64_t>(d.size())) << label;
    ASSERT_GE(d.size(), 2u) << label;
    EXPECT_EQ(cell.comparison.win_rate, wins / static_cast<double>(d.size())) << label;
    if (std::any_of(d.begin(), d.end(), [](double x) { return !std::isfinite(x); })) {
      // A convergence time "never" on one side: no finite mean difference.
      EXPECT_FALSE(std::isfinite(cell.comparison.mean_diff)) << label;
      continue;
    }
    const double scale = std::abs(*std::max_element(
        d.begin(), d.end(), [](double x, double y) { return std::abs(x) < std::abs(y); }));
    EXPECT_NEAR(cell.comparison.mean_diff,
                std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size()),
                1e-14 * scale)
        << label;
  }

  // Divergence per case and estimator, failures per case: counted from the records.
  ASSERT_EQ(summary.diverged.size(), kWrittenCases.size() * kEstimators.size());
  std::int64_t diverged_total = 0;
  for (const vocabulary::DivergenceCount& count : summary.diverged) {
    std::int64_t want = 0;
    for (const TrialRecord& r : all_)
      if (!r.failed && r.plant == count.where.plant && r.scenario == count.where.scenario &&
          r.measurement == count.where.measurement)
        want += r.result.outcome(count.estimator)->diverged;
    EXPECT_EQ(count.trials, want) << count.where.label() << " "
                                  << vocabulary::info(count.estimator).name;
    diverged_total += want;
  }
  EXPECT_GT(diverged_total, 0);
  std::int64_t failed_listed = 0;
  for (const vocabulary::FailureReason& reason : summary.failure_reasons) {
    std::int64_t want = 0, first = std::numeric_limits<std::int64_t>::max();
    for (const TrialRecord& r : all_)
      if (r.failed && r.plant == reason.where.plant && r.scenario == reason.where.scenario &&
          r.measurement == reason.where.measurement) {
        ++want;
        first = std::min(first, r.trial);
      }
    EXPECT_EQ(reason.count, want) << reason.where.label();
    EXPECT_EQ(reason.first_trial, first) << reason.where.label();
    failed_listed += reason.count;
  }
  EXPECT_EQ(failed_listed, summary.failed_trials);
  EXPECT_EQ(summary.campaign.trials_stored, 13);
}

/// The records of the trials [first, end), in blocks of 4 in index order.
std::vector<std::vector<TrialRecord>> blocks_of(std::int64_t first, std::int64_t end) {
  std::vector<std::vector<TrialRecord>> blocks;
  for (std::int64_t b = first; b < end; b += 4) {
    std::vector<std::int64_t> trials;
    for (std::int64_t t = b; t < std::min(end, b + 4); ++t) trials.push_back(t);
    blocks.push_back(make_records(trials));
  }
  return blocks;
}

TEST(ShardMerge, TwoShardsMergedHoldTheRowsOfTheUnshardedStore) {
  const std::filesystem::path dir = hinfmc::testing::scratch_directory("store");
  constexpr std::int64_t n = 12, k = 5;
  CampaignRecord whole = campaign_record(n, 0, n);
  CampaignRecord low = campaign_record(n, 0, k), high = campaign_record(n, k, n);
  low.shard_count = high.shard_count = 2;
  high.shard_index = 1;
  high.started_at = "2026-12-19T09:30:00Z";  // the earlier start: the merged campaign's
  write_store(dir / "whole", whole, blocks_of(0, n), "2026-12-19T12:00:00Z");
  write_store(dir / "low", low, blocks_of(0, k), "2026-12-19T12:30:00Z");
  write_store(dir / "high", high, blocks_of(k, n), "2026-12-19T11:00:00Z");

  const ResultReader direct = ResultReader::open_directory((dir / "whole").string());
  // In either order of the shards: the rows do not depend on the order of the copies.
  for (const std::vector<std::string>& shards :
       {std::vector<std::string>{(dir / "low").string(), (dir / "high").string()},
        std::vector<std::string>{(dir / "high").string(), (dir / "low").string()}}) {
    const std::filesystem::path out =
        dir / ("merged-from-" + std::filesystem::path(shards[0]).filename().string());
    {
      const MergeSummary merge = merge_shards(shards, out.string());
      EXPECT_EQ(merge.first_trial, 0);
      EXPECT_EQ(merge.end_trial, n);
      EXPECT_EQ(merge.shards, 2u);
    }
    const ResultReader merged = ResultReader::open_directory(out.string());
    expect_same_rows(merged.export_rows(), direct.export_rows());
    // And both are the rows of the records themselves.
    std::vector<TrialRecord> records;
    for (const auto& block : blocks_of(0, n))
      records.insert(records.end(), block.begin(), block.end());
    expect_same_rows(merged.export_rows(), expected_rows(records));
    EXPECT_TRUE(merged.completed_trials() == direct.completed_trials());
    EXPECT_EQ(merged.completed_trials().count(), n);
    const auto merged_series = merged.representative_series();
    const auto direct_series = direct.representative_series();
    ASSERT_EQ(merged_series.size(), direct_series.size());
    for (std::size_t i = 0; i < merged_series.size(); ++i) {
      ASSERT_EQ(merged_series[i].rows.size(), direct_series[i].rows.size());
      for (std::size_t r = 0; r < merged_series[i].rows.size(); ++r)
        for (std::size_t c = 0; c < vocabulary::kSeriesWidth; ++c)
          EXPECT_TRUE(same_bits(merged_series[i].rows[r][c], direct_series[i].rows[r][c]));
    }
    const CampaignRecord c = merged.campaign();
    EXPECT_EQ(c.shard_index, 0);
    EXPECT_EQ(c.shard_count, 1);
    EXPECT_EQ(c.first_trial, 0);
    EXPECT_EQ(c.end_trial, n);
    EXPECT_EQ(c.config_json, whole.config_json);
    EXPECT_EQ(c.started_at, "2026-12-19T09:30:00Z");
    EXPECT_EQ(c.finished_at, "2026-12-19T12:30:00Z");
  }
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

TEST(ShardMerge, RefusesShardsThatDoNotCoverTheCampaignOnceAndWritesNothing) {
  const std::filesystem::path dir = hinfmc::testing::scratch_directory("store");
  constexpr std::int64_t n = 12;
  auto shard = [&](const char* name, std::int64_t first, std::int64_t end, const char* finished) {
    CampaignRecord c = campaign_record(n, first, end);
    c.shard_count = 3;
    write_store(dir / name, c, blocks_of(first, end), finished);
    return (dir / name).string();
  };
  const std::string a = shard("a", 0, 5, "2026-12-19T12:00:00Z");
  const std::string overlapping = shard("b", 4, 12, "2026-12-19T12:00:00Z");
  const std::string after_gap = shard("c", 6, 12, "2026-12-19T12:00:00Z");
  const std::string unfinished = shard("d", 5, 12, "");
  CampaignRecord other = campaign_record(n, 5, 12);
  other.config_json = R"({"campaign": {"estimators": ["hinf", "ekf"]}})";
  write_store(dir / "e", other, {}, "2026-12-19T12:00:00Z");
  const std::string foreign = (dir / "e").string();

  for (const std::vector<std::string>& shards :
       {std::vector<std::string>{a, overlapping}, std::vector<std::string>{a, after_gap},
        std::vector<std::string>{a, unfinished}, std::vector<std::string>{a, foreign},
        std::vector<std::string>{a}}) {
    const std::string out = (dir / "out").string();
    EXPECT_THROW(merge_shards(shards, out), InputError) << shards.back();
    EXPECT_FALSE(std::filesystem::exists(results_database_path(out))) << shards.back();
  }
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hinfmc::study
