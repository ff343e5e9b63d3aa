// Statistics of DESIGN.md §7 against independent results: R's documented examples and
// type-7 quantiles worked by hand, Student t quantiles computed to 30 digits with mpmath,
// and Wilcoxon null distributions obtained here by brute-force enumeration of all 2^n
// sign assignments or by a probability recursion written independently of the library.
#include "hinfmc/statistics/statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace hinfmc::statistics {
namespace {

// Uniform on [0, 1) from the top 53 bits, independent of the standard library's
// distribution implementations.
double uniform01(std::mt19937_64& generator) {
  return static_cast<double>(generator() >> 11) * 0x1.0p-53;
}

// 1-based average ranks of |d| computed by counting: rank_i = #{|d_j| < |d_i|} +
// (#{|d_j| = |d_i|} + 1) / 2.
std::vector<double> average_ranks_by_counting(const std::vector<double>& d) {
  std::vector<double> ranks;
  for (const double di : d) {
    double below = 0, equal = 0;
    for (const double dj : d) {
      if (std::fabs(dj) < std::fabs(di)) below += 1;
      if (std::fabs(dj) == std::fabs(di)) equal += 1;
    }
    ranks.push_back(below + (equal + 1) / 2);
  }
  return ranks;
}

double positive_rank_sum(const std::vector<double>& d, const std::vector<double>& ranks) {
  double v = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d[i] > 0) v += ranks[i];
  return v;
}

// Two-sided p-value from the null distribution of W = Σ_i s_i r_i (s_i ∈ {0, 1} fair coins)
// by a probability recursion over doubled ranks 2 r_i (integers even with average ranks):
// P_k(w) = (P_{k−1}(w) + P_{k−1}(w − 2 r_k)) / 2.
double two_sided_p_by_recursion(const std::vector<double>& ranks, double v) {
  int total = 0;
  for (const double r : ranks) total += static_cast<int>(std::lround(2 * r));
  std::vector<long double> probability(static_cast<std::size_t>(total + 1), 0.0L);
  probability[0] = 1.0L;
  for (const double r : ranks) {
    const int step = static_cast<int>(std::lround(2 * r));
    std::vector<long double> next(probability.size(), 0.0L);
    for (int w = 0; w <= total; ++w) {
      next[w] += probability[w] / 2;
      if (w + step <= total) next[w + step] += probability[w] / 2;
    }
    probability = next;
  }
  const int w = static_cast<int>(std::lround(2 * v));
  long double at_most = 0, at_least = 0;
  for (int s = 0; s <= total; ++s) {
    if (s <= w) at_most += probability[s];
    if (s >= w) at_least += probability[s];
  }
  return std::min(1.0, static_cast<double>(2 * std::min(at_most, at_least)));
}

// R: example(wilcox.test), "Hollander & Wolfe (1973), 29f. Hamilton depression scale".
const std::vector<double> kHamiltonX = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
const std::vector<double> kHamiltonY = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};

TEST(StatisticsWilcoxon, RDocumentedPairedExample) {
  // wilcox.test(x, y, paired = TRUE) reports V = 40, p-value = 0.03906. The negative
  // differences have ranks 2 and 3, so V = 45 − 5 = 40; P(V ≥ 40) = P(V ≤ 5) = 10/512
  // (subsets of {1..9} with sum ≤ 5: {}, 1, 2, 3, 4, 5, 12, 13, 14, 23), p = 20/512.
  std::vector<double> d;
  for (std::size_t i = 0; i < kHamiltonX.size(); ++i) d.push_back(kHamiltonX[i] - kHamiltonY[i]);
  const WilcoxonResult result = wilcoxon_signed_rank(d);
  EXPECT_EQ(result.statistic, 40.0);
  EXPECT_EQ(result.n_used, 9);
  EXPECT_TRUE(result.exact);
  EXPECT_DOUBLE_EQ(result.p_value, 20.0 / 512.0);

  // The same through the paired comparison (R² style: higher is better for x).
  const PairedComparison comparison = compare_paired(kHamiltonX, kHamiltonY, Better::Higher);
  EXPECT_EQ(comparison.n, 9);
  EXPECT_EQ(comparison.wilcoxon_statistic, 40.0);
  EXPECT_DOUBLE_EQ(comparison.wilcoxon_p, 20.0 / 512.0);
  EXPECT_TRUE(comparison.wilcoxon_exact);
  EXPECT_DOUBLE_EQ(comparison.win_rate, 7.0 / 9.0);  // 7 positive differences
}

TEST(StatisticsWilcoxon, ExactMatchesBruteForceEnumeration) {
  std::mt19937_64 generator(20240611);
  for (int n = 12; n <= 18; ++n) {
    // A location shift that grows with n, so the p-values span small and large values.
    const double shift = 0.04 * (n - 12);
    std::vector<double> d;
    for (int i = 0; i < n; ++i) d.push_back(uniform01(generator) - 0.5 + shift);
    const std::vector<double> ranks = average_ranks_by_counting(d);
    const double v = positive_rank_sum(d, ranks);

    // All 2^n sign assignments: each subset of pairs made positive is equally likely under H0.
    std::int64_t at_most = 0, at_least = 0;
    for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
      double w = 0;
      for (int i = 0; i < n; ++i)
        if (mask & (1u << i)) w += ranks[i];
      if (w <= v) ++at_most;
      if (w >= v) ++at_least;
    }
    const double expected =
        std::min(1.0, 2.0 * static_cast<double>(std::min(at_most, at_least)) / (1 << n));

    const WilcoxonResult result = wilcoxon_signed_rank(d);
    EXPECT_TRUE(result.exact) << "n = " << n;
    EXPECT_EQ(result.n_used, n);
    EXPECT_EQ(result.statistic, v) << "n = " << n;
    EXPECT_DOUBLE_EQ(result.p_value, expected) << "n = " << n << ", V = " << v;
  }
}

TEST(StatisticsWilcoxon, NormalApproximationMatchesExactDistributionAtN60) {
  // n = 60 > 50 uses the normal approximation; compare with the exact null distribution
  // of the untied ranks 1..60 computed by the independent recursion above. The leading
  // error of the continuity-corrected normal approximation is the Edgeworth kurtosis term:
  // V = Σ k B_k with B_k ~ Bernoulli(1/2) has excess kurtosis γ₂ = −(Σ k⁴/8)/σ⁴ ≈ −3.6/n
  // = −0.06, giving a two-sided p error ≈ 2 |γ₂|/24 · φ(z) |z³ − 3z| ≤ 2.8e-3 (largest
  // near z ≈ 0.74, p ≈ 0.46).
  std::mt19937_64 generator(7);
  for (const double shift : {0.0, 0.03, 0.07, 0.12, 0.2}) {
    std::vector<double> d;
    for (int i = 0; i < 60; ++i) d.push_back(uniform01(generator) - 0.5 + shift);
    const std::vector<double> ranks = average_ranks_by_counting(d);
    const double v = positive_rank_sum(d, ranks);
    const WilcoxonResult result = wilcoxon_signed_rank(d);
    EXPECT_FALSE(result.exact);
    EXPECT_EQ(result.statistic, v);
    EXPECT_NEAR(result.p_value, two_sided_p_by_recursion(ranks, v), 3.5e-3)
        << "shift = " << shift << ", V = " << v;
  }
}

TEST(StatisticsWilcoxon, TieCorrectedNormalApproximationWorkedByHand) {
  // d = −1, 2, −2, 3, 3, 3, 4, 5. |d| ranks: 1 → 1; 2, 2 → 2.5; 3, 3, 3 → 5; 4 → 7; 5 → 8.
  // V = 2.5 + 3·5 + 7 + 8 = 32.5. Ties force the normal approximation:
  //   μ = 8·9/4 = 18,  σ² = 8·9·17/24 − ((2³ − 2) + (3³ − 3))/48 = 51 − 0.625 = 50.375,
  //   z = (32.5 − 18 − 0.5)/√50.375 = 1.9725158702937713,
  //   p = 2(1 − Φ(z)) = erfc(z/√2) = 0.048550746423148178 (mpmath, 30 digits).
  const WilcoxonResult result = wilcoxon_signed_rank({-1, 2, -2, 3, 3, 3, 4, 5});
  EXPECT_FALSE(result.exact);
  EXPECT_EQ(result.n_used, 8);
  EXPECT_EQ(result.statistic, 32.5);
  EXPECT_NEAR(result.p_value, 0.048550746423148178, 1e-14);
  EXPECT_NEAR(result.p_value, std::erfc(14 / std::sqrt(50.375) / std::sqrt(2.0)), 1e-14);
}

TEST(StatisticsWilcoxon, TieCorrectedApproximationCloseToExactConditionalDistribution) {
  // n = 60 differences of magnitude 1..5 (five groups of about 12 tied |d|), positive with
  // probability q. The exact null distribution of V given these average ranks comes from the
  // recursion over doubled ranks; the tie-corrected normal approximation stays close to it
  // (observed differences up to 3.2e-3 with this seed: the kurtosis error of the untied case
  // below plus the coarser lattice of tied ranks, which the 0.5 continuity correction does
  // not fully account for).
  std::mt19937_64 generator(11);
  for (const double q : {0.5, 0.55, 0.6, 0.65, 0.7}) {
    std::vector<double> d;
    for (int i = 0; i < 60; ++i) {
      const double magnitude = 1 + std::floor(uniform01(generator) * 5);
      d.push_back(uniform01(generator) < q ? magnitude : -magnitude);
    }
    const std::vector<double> ranks = average_ranks_by_counting(d);
    const double v = positive_rank_sum(d, ranks);
    const WilcoxonResult result = wilcoxon_signed_rank(d);
    EXPECT_FALSE(result.exact);
    EXPECT_EQ(result.statistic, v);
    EXPECT_NEAR(result.p_value, two_sided_p_by_recursion(ranks, v), 5e-3)
        << "q = " << q << ", V = " << v;
  }
}

TEST(StatisticsWilcoxon, ZerosAndNaNAreDroppedBeforeRanking) {
  // Left: 1, −2, 3 with ranks 1, 2, 3; V = 4. Subset sums of {1, 2, 3}: 0 1 2 3 3 4 5 6,
  // P(V ≥ 4) = 3/8, P(V ≤ 4) = 6/8, p = 2 · 3/8 = 0.75.
  const WilcoxonResult result = wilcoxon_signed_rank({0, 1, std::nan(""), -2, 0, 3});
  EXPECT_EQ(result.n_used, 3);
  EXPECT_TRUE(result.exact);
  EXPECT_EQ(result.statistic, 4.0);
  EXPECT_DOUBLE_EQ(result.p_value, 0.75);

  const WilcoxonResult none = wilcoxon_signed_rank({0, 0});
  EXPECT_EQ(none.n_used, 0);
  EXPECT_EQ(none.statistic, 0.0);
  EXPECT_TRUE(std::isnan(none.p_value));

  // A single positive difference: P(V ≥ 1) = 1/2, so p = 1.
  EXPECT_DOUBLE_EQ(wilcoxon_signed_rank({2.5}).p_value, 1.0);
}

TEST(StatisticsWilcoxon, ExactUpToFiftyAndSymmetricUnderSignFlip) {
  std::mt19937_64 generator(3);
  std::vector<double> d;
  for (int i = 0; i < 51; ++i) d.push_back(uniform01(generator) - 0.4);
  std::vector<double> first50(d.begin(), d.begin() + 50);
  const WilcoxonResult at50 = wilcoxon_signed_rank(first50);
  EXPECT_TRUE(at50.exact);
  EXPECT_NEAR(at50.p_value,
              two_sided_p_by_recursion(average_ranks_by_counting(first50), at50.statistic), 1e-13);
  EXPECT_FALSE(wilcoxon_signed_rank(d).exact);

  // Flipping every sign maps V to n(n + 1)/2 − V and leaves the two-sided p unchanged.
  std::vector<double> flipped;
  for (const double x : first50) flipped.push_back(-x);
  const WilcoxonResult mirrored = wilcoxon_signed_rank(flipped);
  EXPECT_EQ(mirrored.statistic, 50.0 * 51.0 / 2.0 - at50.statistic);
  EXPECT_DOUBLE_EQ(mirrored.p_value, at50.p_value);
}

TEST(StatisticsSummary, TypeSevenQuantilesOfOneToTen) {
  // R: quantile(1:10, c(0.05, 0.5, 0.95)) = 1.45, 5.5, 9.55 (h = 9p: 0.45, 4.5, 8.55).
  std::vector<double> values;
  for (int i = 10; i >= 1; --i) values.push_back(i);  // unsorted on purpose
  const Summary s = summarize(values);
  EXPECT_EQ(s.n, 10);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_NEAR(s.p05, 1.45, 1e-14);
  EXPECT_NEAR(s.median, 5.5, 1e-14);
  EXPECT_NEAR(s.p95, 9.55, 1e-14);
  EXPECT_EQ(s.max, 10.0);
  EXPECT_NEAR(s.mean, 5.5, 1e-14);
  // var(1:10) = Σ (i − 5.5)² / 9 = 82.5 / 9.
  EXPECT_NEAR(s.std, std::sqrt(82.5 / 9), 1e-14);
  // t_{0.975, 9} = 2.26215716279820554... (mpmath).
  EXPECT_NEAR(s.ci95, 2.2621571627982055 * s.std / std::sqrt(10.0), 1e-10);
}

TEST(StatisticsSummary, TypeSevenQuantilesOfAnUnevenSample) {
  // Sorted −2, 0.5, 3.1, 4, 7 (n = 5, h = 4p):
  //   p05: h = 0.2 → −2 + 0.2 · 2.5 = −1.5;  median: h = 2 → 3.1;  p95: h = 3.8 → 4 + 0.8 · 3 = 6.4
  //   p25: h = 1 → 0.5 exactly;  p = 0.6: h = 2.4 → 3.1 + 0.4 · 0.9 = 3.46.
  const std::vector<double> sorted = {-2, 0.5, 3.1, 4, 7};
  const Summary s = summarize({3.1, -2, 7, 0.5, 4});
  EXPECT_NEAR(s.p05, -1.5, 1e-14);
  EXPECT_EQ(s.median, 3.1);
  EXPECT_NEAR(s.p95, 6.4, 1e-14);
  EXPECT_EQ(quantile_sorted(sorted, 0.25), 0.5);
  EXPECT_NEAR(quantile_sorted(sorted, 0.6), 3.46, 1e-14);
  EXPECT_EQ(quantile_sorted(sorted, 0.0), -2.0);
  EXPECT_EQ(quantile_sorted(sorted, 1.0), 7.0);
  EXPECT_TRUE(std::isnan(quantile_sorted({}, 0.5)));
  EXPECT_THROW(quantile_sorted(sorted, 1.5), std::invalid_argument);
  EXPECT_THROW(quantile_sorted(sorted, -0.1), std::invalid_argument);
  EXPECT_THROW(quantile_sorted(sorted, std::nan("")), std::invalid_argument);
}

TEST(StatisticsSummary, MeanAndStdMatchTwoPassFormula) {
  // Large offset relative to the spread: a naive Σx² − n x̄² would lose most digits.
  std::mt19937_64 generator(42);
  std::vector<double> values;
  for (int i = 0; i < 1001; ++i) values.push_back(1e6 + uniform01(generator));
  double mean = 0;
  for (const double x : values) mean += x;
  mean /= static_cast<double>(values.size());
  double sum_squares = 0;
  for (const double x : values) sum_squares += (x - mean) * (x - mean);
  const double std = std::sqrt(sum_squares / static_cast<double>(values.size() - 1));

  const Summary s = summarize(values);
  EXPECT_EQ(s.n, 1001);
  EXPECT_NEAR(s.mean, mean, 1e-14 * mean);
  EXPECT_NEAR(s.std, std, 1e-8 * std);
  EXPECT_LE(s.min, s.p05);
  EXPECT_LE(s.p05, s.median);
  EXPECT_LE(s.median, s.p95);
  EXPECT_LE(s.p95, s.max);
}

TEST(StatisticsSummary, EdgeCases) {
  const Summary empty = summarize({});
  EXPECT_EQ(empty.n, 0);
  for (const double field : {empty.mean, empty.std, empty.ci95, empty.min, empty.p05, empty.median,
                             empty.p95, empty.max})
    EXPECT_TRUE(std::isnan(field));

  const Summary one = summarize({2.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 2.5);
  EXPECT_TRUE(std::isnan(one.std));
  EXPECT_TRUE(std::isnan(one.ci95));
  for (const double field : {one.min, one.p05, one.median, one.p95, one.max}) EXPECT_EQ(field, 2.5);

  const Summary constant = summarize({4, 4, 4});
  EXPECT_EQ(constant.std, 0.0);
  EXPECT_EQ(constant.ci95, 0.0);
}

TEST(StatisticsPaired, WinRateCountsTiesHalfInBothDirections) {
  // a − b = −1, 0, 2, −1, −1 (plus two pairs with a NaN, dropped).
  const std::vector<double> a = {1, 2, 3, 4, 5, std::nan(""), 2};
  const std::vector<double> b = {2, 2, 1, 5, 6, 1, std::nan("")};
  const PairedComparison lower = compare_paired(a, b, Better::Lower);
  EXPECT_EQ(lower.n, 5);
  EXPECT_DOUBLE_EQ(lower.win_rate, (3 + 0.5) / 5);  // a < b three times, one tie
  const PairedComparison higher = compare_paired(a, b, Better::Higher);
  EXPECT_DOUBLE_EQ(higher.win_rate, (1 + 0.5) / 5);  // a > b once, one tie
  EXPECT_DOUBLE_EQ(lower.win_rate + higher.win_rate, 1.0);

  // Mean difference −0.2; deviations −0.8, 0.2, 2.2, −0.8, −0.8 give Σ = 6.8, sd = √1.7;
  // t_{0.975, 4} = 2.77644510519779436 (mpmath).
  EXPECT_NEAR(lower.mean_diff, -0.2, 1e-15);
  EXPECT_NEAR(lower.ci95, 2.7764451051977944 * std::sqrt(1.7) / std::sqrt(5.0), 1e-12);
  EXPECT_EQ(higher.mean_diff, lower.mean_diff);
  EXPECT_EQ(higher.ci95, lower.ci95);

  // The Wilcoxon part drops the zero difference: |d| = 1, 2, 1, 1 → ranks 2, 4, 2, 2 (tied),
  // V = 4 (only d = 2 is positive), normal approximation because of the ties.
  EXPECT_EQ(lower.wilcoxon_n, 4);
  EXPECT_EQ(lower.wilcoxon_statistic, 4.0);
  EXPECT_FALSE(lower.wilcoxon_exact);
  EXPECT_EQ(lower.wilcoxon_p, wilcoxon_signed_rank({-1, 0, 2, -1, -1}).p_value);
}

TEST(StatisticsPaired, EdgeCases) {
  EXPECT_THROW(compare_paired({1, 2}, {1}, Better::Lower), std::invalid_argument);
  const PairedComparison none = compare_paired({std::nan("")}, {1}, Better::Lower);
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.mean_diff));
  EXPECT_TRUE(std::isnan(none.win_rate));
  EXPECT_TRUE(std::isnan(none.wilcoxon_p));
  const PairedComparison single = compare_paired({1}, {3}, Better::Lower);
  EXPECT_EQ(single.n, 1);
  EXPECT_EQ(single.mean_diff, -2.0);
  EXPECT_TRUE(std::isnan(single.ci95));
  EXPECT_EQ(single.win_rate, 1.0);
}

TEST(StatisticsRunningMoments, MergeEqualsSequentialAccumulation) {
  std::mt19937_64 generator(5);
  std::vector<double> values;
  for (int i = 0; i < 1000; ++i) values.push_back(50 + 3 * uniform01(generator));

  RunningMoments sequential;
  for (const double x : values) sequential.add(x);
  // Uneven chunks, merged in order, with an empty accumulator on both sides of a merge.
  RunningMoments merged, empty;
  merged.merge(empty);
  std::size_t begin = 0;
  for (const std::size_t end :
       {std::size_t{1}, std::size_t{137}, std::size_t{600}, values.size()}) {
    RunningMoments chunk;
    for (std::size_t i = begin; i < end; ++i) chunk.add(values[i]);
    merged.merge(chunk);
    begin = end;
  }
  merged.merge(empty);
  EXPECT_EQ(merged.n(), sequential.n());
  EXPECT_NEAR(merged.mean(), sequential.mean(), 1e-12 * std::fabs(sequential.mean()));
  EXPECT_NEAR(merged.variance(), sequential.variance(), 1e-12 * sequential.variance());

  double mean = 0;
  for (const double x : values) mean += x / static_cast<double>(values.size());
  double sum_squares = 0;
  for (const double x : values) sum_squares += (x - mean) * (x - mean);
  EXPECT_NEAR(sequential.variance(), sum_squares / 999, 1e-12 * sequential.variance());
  EXPECT_NEAR(sequential.stddev(), std::sqrt(sum_squares / 999), 1e-12);

  RunningMoments fresh;
  EXPECT_EQ(fresh.n(), 0);
  EXPECT_TRUE(std::isnan(fresh.mean()));
  fresh.add(7);
  EXPECT_EQ(fresh.mean(), 7.0);
  EXPECT_TRUE(std::isnan(fresh.variance()));
}

}  // namespace
}  // namespace hinfmc::statistics

namespace hinfmc::statistics {
namespace {

// R 4.x: p.adjust(c(0.01, 0.02, 0.03, 0.04, 0.05), "holm") is 0.05 0.08 0.09 0.09 0.09, and
// p.adjust(c(0.01, 0.04, 0.03, 0.005, NA, 0.5), "holm") is 0.040 0.090 0.090 0.025 NA 0.500
// (NA dropped from m = 5; the running maximum carries 0.09 to the fourth-smallest value).
TEST(Holm, MatchesRsPAdjust) {
  const std::vector<double> a = holm_adjust({0.01, 0.02, 0.03, 0.04, 0.05});
  const std::vector<double> expected_a{0.05, 0.08, 0.09, 0.09, 0.09};
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], expected_a[i], 1e-15) << i;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> b = holm_adjust({0.01, 0.04, 0.03, 0.005, nan, 0.5});
  const std::vector<double> expected_b{0.04, 0.09, 0.09, 0.025, nan, 0.5};
  for (std::size_t i = 0; i < b.size(); ++i)
    if (std::isnan(expected_b[i]))
      EXPECT_TRUE(std::isnan(b[i]));
    else
      EXPECT_NEAR(b[i], expected_b[i], 1e-15) << i;
  // Capped at 1; a family of one is unadjusted; an empty family is empty.
  EXPECT_EQ(holm_adjust({0.6, 0.7})[1], 1.0);
  EXPECT_EQ(holm_adjust({0.3})[0], 0.3);
  EXPECT_TRUE(holm_adjust({}).empty());
}

}  // namespace
}  // namespace hinfmc::statistics

// Crossovers on synthetic curves whose crossing is known in closed form.
TEST(Crossings, LinearDifferenceCrossesAtItsZeroBracketedBySignificantPoints) {
  // d(x) = x − 2 at x = 0, 1, 2.5, 3, 4 with half-width 0.5: zero at 2. The nearest points
  // whose CI excludes zero: below, x = 1 (|−1| > 0.5); above, not 2.5 (0.5 is not > 0.5) but 3.
  // Below 2 the difference is negative (a better for lower-is-better).
  const std::vector<double> x{0, 1, 2.5, 3, 4};
  std::vector<double> d, h;
  for (double v : x) {
    d.push_back(v - 2);
    h.push_back(0.5);
  }
  const auto crossings = hinfmc::statistics::find_crossings(x, d, h, false);
  ASSERT_EQ(crossings.size(), 1u);
  EXPECT_NEAR(crossings[0].at, 2.0, 1e-12);
  EXPECT_EQ(crossings[0].lo, 1.0);
  EXPECT_EQ(crossings[0].hi, 3.0);
  EXPECT_FALSE(crossings[0].lo_open);
  EXPECT_FALSE(crossings[0].hi_open);
  EXPECT_TRUE(crossings[0].negative_below);
}

TEST(Crossings, LogAxisInterpolatesInLogX) {
  // In u = log10 x the difference runs from −1 at u = 0 to 0.5 at u = 2: zero at u = 4/3.
  const std::vector<double> x{0.1, 1, 100, 1000}, d{-2, -1, 0.5, 1}, h{0.25, 0.25, 0.25, 0.25};
  const auto crossings = hinfmc::statistics::find_crossings(x, d, h, true);
  ASSERT_EQ(crossings.size(), 1u);
  EXPECT_NEAR(std::log10(crossings[0].at), 4.0 / 3.0, 1e-12);
  EXPECT_EQ(crossings[0].lo, 1.0);
  EXPECT_EQ(crossings[0].hi, 100.0);
  EXPECT_TRUE(crossings[0].negative_below);
}

TEST(Crossings, WithoutASignificantPointTheBracketIsOpenToTheEnds) {
  const std::vector<double> x{0, 1, 2}, d{-0.1, 0.1, 0.3}, h{1, 1, 1};
  const auto crossings = hinfmc::statistics::find_crossings(x, d, h, false);
  ASSERT_EQ(crossings.size(), 1u);
  EXPECT_NEAR(crossings[0].at, 0.5, 1e-12);
  EXPECT_TRUE(crossings[0].lo_open);
  EXPECT_TRUE(crossings[0].hi_open);
  EXPECT_EQ(crossings[0].lo, 0);
  EXPECT_EQ(crossings[0].hi, 2);
}

TEST(Crossings, ZeroAtAPointSkipsUndefinedAndCountsEveryFlip) {
  // − 0 (NaN) + + −: the first crossing is at the zero point, the NaN point is skipped; the
  // second flip is interpolated between 4 and 5.
  const double nan = std::nan("");
  const std::vector<double> x{0, 1, 2, 3, 4, 5}, d{-1, 0, nan, 1, 2, -2},
      h{0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
  const auto crossings = hinfmc::statistics::find_crossings(x, d, h, false);
  ASSERT_EQ(crossings.size(), 2u);
  EXPECT_EQ(crossings[0].at, 1);
  EXPECT_EQ(crossings[0].lo, 0);
  EXPECT_EQ(crossings[0].hi, 3);
  EXPECT_TRUE(crossings[0].negative_below);
  EXPECT_NEAR(crossings[1].at, 4.5, 1e-12);
  EXPECT_EQ(crossings[1].lo, 4);
  EXPECT_EQ(crossings[1].hi, 5);
  EXPECT_FALSE(crossings[1].negative_below);
  // No sign change, no crossing.
  EXPECT_TRUE(hinfmc::statistics::find_crossings(x, {1, 2, 3, 4, 5, 6}, h, false).empty());
}

namespace hinfmc::statistics {
namespace {

// The margin verdicts against values computed independently with SciPy 1.10 (the log-ratio
// mean and sd with numpy, scipy.stats.t for the 95 % CI and the two one-sided tests,
// scipy.stats.wilcoxon for the p-value passed in as the adjusted one of a one-test family):
//   a_i = b_i + 1e-10                  equivalent: the CI is 1 + [0.94, 1.15]·1e-8
//   a_i = 1.5 b_i (1 + 0.01 sin 3i)    b better: the CI [1.4948, 1.5055] lies beyond 1.05
//   a_i = b_i exp(0.5 sin 7i)          inconclusive: the CI [0.871, 1.214] spans the margin
// with b_i = 0.01 (1 + 0.3 sin i), i = 0 … 19, and δ = 0.05.
TEST(MarginVerdict, MatchesAnIndependentTostAndRatioInterval) {
  using statistics::MarginVerdict;
  std::vector<double> b, tiny, ratio15, noisy;
  for (int i = 0; i < 20; ++i) {
    b.push_back(0.01 * (1 + 0.3 * std::sin(i)));
    tiny.push_back(b.back() + 1e-10);
    ratio15.push_back(1.5 * b.back() * (1 + 0.01 * std::sin(3 * i)));
    noisy.push_back(b.back() * std::exp(0.5 * std::sin(7 * i)));
  }
  struct Pinned {
    const std::vector<double>* a;
    double ratio, lo, hi, tost_p, wilcoxon_p, win_rate;
    MarginVerdict verdict;
  };
  const std::vector<Pinned> pinned{
      {&tiny, 1.0000000104439271, 1.0000000093659562, 1.0000000115218977, 3.5521529443808979e-141,
       1.9073486328125e-06, 0.0, MarginVerdict::Equivalent},
      {&ratio15, 1.5001250845050422, 1.4947995845432731, 1.5054695575453001, 1.0,
       1.9073486328125e-06, 0.0, MarginVerdict::Worse},
      {&noisy, 1.0281060159231366, 0.87079151371203822, 1.2138404696567633, 0.39671420460328077,
       0.35466939531524566, 0.425, MarginVerdict::Inconclusive}};
  for (const Pinned& p : pinned) {
    const statistics::RatioComparison r = statistics::compare_ratio(*p.a, b, 0.05);
    EXPECT_EQ(r.n, 20);
    EXPECT_NEAR(r.ratio, p.ratio, 1e-12 * p.ratio);
    EXPECT_NEAR(r.lo, p.lo, 1e-10 * p.lo);
    EXPECT_NEAR(r.hi, p.hi, 1e-10 * p.hi);
    if (p.tost_p > 1e-100)
      EXPECT_NEAR(r.tost_p, p.tost_p, 1e-8 * p.tost_p);
    else
      EXPECT_LT(r.tost_p, 1e-100);
    const statistics::PairedComparison c = statistics::compare_paired(*p.a, b, Better::Lower);
    EXPECT_NEAR(c.win_rate, p.win_rate, 1e-15);
    EXPECT_EQ(statistics::margin_verdict(r, p.wilcoxon_p, c.win_rate, 0.05, 0.05, Better::Lower),
              p.verdict);
  }
  // The mirror of the 1.5 pair: a is the better one by the same interval, inverted.
  const statistics::RatioComparison mirror = statistics::compare_ratio(b, ratio15, 0.05);
  EXPECT_NEAR(mirror.lo, 1 / 1.5054695575453001, 1e-10);
  EXPECT_NEAR(mirror.hi, 1 / 1.4947995845432731, 1e-10);
  EXPECT_EQ(statistics::margin_verdict(mirror, 1.9073486328125e-06, 1.0, 0.05, 0.05, Better::Lower),
            MarginVerdict::Better);
  // Beyond the margin but not significant after the family's adjustment: inconclusive.
  EXPECT_EQ(statistics::margin_verdict(mirror, 0.2, 1.0, 0.05, 0.05, Better::Lower),
            MarginVerdict::Inconclusive);
  // TOST below 0.025 exactly when the 95 % CI is inside the margin.
  for (const Pinned& p : pinned) {
    const statistics::RatioComparison r = statistics::compare_ratio(*p.a, b, 0.05);
    EXPECT_EQ(r.tost_p<0.025, r.lo> 1 / 1.05 && r.hi < 1.05);
  }
  // Identical values: a zero-width interval at 1, equivalent; a value <= 0 drops its pair.
  const statistics::RatioComparison same = statistics::compare_ratio(b, b, 0.05);
  EXPECT_EQ(same.ratio, 1.0);
  EXPECT_EQ(same.tost_p, 0.0);
  std::vector<double> with_zero = b;
  with_zero[3] = 0;
  EXPECT_EQ(statistics::compare_ratio(with_zero, b, 0.05).n, 19);
  EXPECT_THROW(statistics::compare_ratio(b, b, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace hinfmc::statistics
