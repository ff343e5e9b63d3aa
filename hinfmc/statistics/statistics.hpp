#pragma once
// The statistics library (below study/ and reports/): statistics of DESIGN.md §7 over the
// per-trial metrics of a campaign: descriptive
// summaries (n, mean, std, quantiles, 95 % CI of the mean), the paired comparison of two
// estimators on the same trials (mean difference with CI, win rate, Wilcoxon signed-rank
// test), and streaming moments (the report's running Monte Carlo mean and band).
//
// Conventions shared by every function here:
//  - Pure functions of their arguments: no I/O, no global state, no randomness.
//  - Thread safety: every free function only reads its arguments and may be called
//    concurrently from any number of threads. A RunningMoments object is not
//    synchronized; give each thread its own and combine them with merge().
//  - Units: results carry the unit of the input values (ci95, mean_diff, std), except
//    p-values, win rates and statistics, which are dimensionless.
//  - An undefined result (too few values) is NaN, never an exception; exceptions are
//    reserved for calls that break a precondition (mismatched lengths, p outside [0, 1]).
//  - Distribution functions (Student t, normal) come from Boost.Math.
#include <cstdint>
#include <limits>
#include <vector>

namespace hinfmc::statistics {

/// Descriptive statistics of one sample. Every field is NaN when it is undefined.
struct Summary {
  std::int64_t n = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  /// Sample standard deviation, n − 1 denominator; NaN when n < 2.
  double std = std::numeric_limits<double>::quiet_NaN();
  /// Half-width of the 95 % confidence interval of the mean,
  /// t_{0.975, n−1} · std / √n (Student t quantile); NaN when n < 2.
  double ci95 = std::numeric_limits<double>::quiet_NaN();
  double min = std::numeric_limits<double>::quiet_NaN();
  double p05 = std::numeric_limits<double>::quiet_NaN();  ///< 5 % quantile, type 7
  double median = std::numeric_limits<double>::quiet_NaN();
  double p95 = std::numeric_limits<double>::quiet_NaN();  ///< 95 % quantile, type 7
  double max = std::numeric_limits<double>::quiet_NaN();
};

/// Summarizes a sample of finite values (the caller excludes NaN; diverged trials are
/// counted by the caller, not here).
///   sort the values;  mean, std by Welford's update (RunningMoments);
///   ci95 = t_{0.975, n−1} · std / √n;  min, p05, median, p95, max by quantile_sorted().
/// Edge cases: n = 0 gives n = 0 and every other field NaN; n = 1 gives mean and all
/// quantiles equal to the value and std = ci95 = NaN; a constant sample gives std = 0
/// and ci95 = 0.
Summary summarize(std::vector<double> values);

/// Quantile p ∈ [0, 1] of an ascending-sorted sample by linear interpolation between
/// order statistics (Hyndman & Fan type 7, R's default quantile()):
///   h = (n − 1) p,  j = ⌊h⌋,  Q = x[j] + (h − j)(x[j+1] − x[j])  (x[j] alone when j = n − 1).
/// `sorted` must be sorted ascending (not checked). Returns NaN for an empty sample.
/// Throws std::invalid_argument when p is NaN or outside [0, 1].
double quantile_sorted(const std::vector<double>& sorted, double p);

/// Which direction of a metric is better: RMSE and NRMSE are Lower, R² is Higher.
enum class Better { Lower, Higher };

/// Result of the two-sided Wilcoxon signed-rank test for H0: the differences are
/// symmetric about 0 (median 0).
struct WilcoxonResult {
  /// V = sum of the ranks of |d_i| over the positive d_i (R's "V"); average ranks for ties.
  /// 0 when no non-zero difference remains.
  double statistic = 0;
  /// Two-sided p-value; NaN when no non-zero difference remains (n_used = 0).
  double p_value = std::numeric_limits<double>::quiet_NaN();
  std::int64_t n_used = 0;  ///< number of non-zero, non-NaN differences ranked
  bool exact = false;       ///< true: exact null distribution; false: normal approximation
};

/// Two-sided Wilcoxon signed-rank test on paired differences d_i.
///   drop NaN d_i, then drop d_i = 0 (Wilcoxon's zero method, as R does);  n = count left
///   r_i = rank of |d_i| among the n, ties get their average rank;  V = Σ_{d_i > 0} r_i
///   exact when n ≤ 50 and no two |d_i| are equal:
///     the null distribution of V is that of the sum of a uniformly random subset of
///     {1..n}; its counts c(s), s = 0..n(n+1)/2, come from the recursion over k = 1..n
///     c_k(s) = c_{k−1}(s) + c_{k−1}(s − k) (exact in 64-bit integers, ≤ 2^50 subsets);
///     P(V ≤ v) = Σ_{s ≤ v} c(s) / 2^n,  p = min(1, 2 · min(P(V ≤ v), P(V ≥ v)))
///   otherwise the normal approximation with tie correction and continuity correction 0.5
///   (R's wilcox.test(correct = TRUE)):
///     μ = n(n + 1)/4,  σ² = n(n + 1)(2n + 1)/24 − Σ_groups (t³ − t)/48
///     (t = size of each group of equal |d_i|),  z = (V − μ − sign(V − μ) · 0.5) / σ,
///     p = 2 · min(Φ(z), 1 − Φ(z)).
/// Differences from R: R also switches to the normal approximation when zeros were
/// dropped, and its exact threshold is n < 50; here zeros are dropped first and the
/// exact distribution of the remaining n ranks is used when n ≤ 50 without ties.
/// Ties and zeros are detected by exact floating-point equality, as in R.
WilcoxonResult wilcoxon_signed_rank(const std::vector<double>& differences);

/// Paired comparison of estimator a (H∞) against estimator b (EKF) over the same trials.
struct PairedComparison {
  std::int64_t n = 0;  ///< pairs used (pairs where a_i or b_i is NaN are dropped)
  /// Mean of d_i = a_i − b_i; NaN when n = 0.
  double mean_diff = std::numeric_limits<double>::quiet_NaN();
  /// Half-width of the 95 % CI of mean_diff, t_{0.975, n−1} · sd(d) / √n; NaN when n < 2.
  double ci95 = std::numeric_limits<double>::quiet_NaN();
  /// Fraction of pairs where a is strictly better than b by `better`, ties (a_i = b_i)
  /// counting one half; NaN when n = 0.
  double win_rate = std::numeric_limits<double>::quiet_NaN();
  /// Two-sided Wilcoxon signed-rank p-value of the d_i (see wilcoxon_signed_rank()).
  double wilcoxon_p = std::numeric_limits<double>::quiet_NaN();
  /// Its V = sum of the ranks of the positive d_i (pairs where a_i > b_i).
  double wilcoxon_statistic = 0;
  std::int64_t wilcoxon_n = 0;  ///< pairs with d_i ≠ 0 that the test ranked
  bool wilcoxon_exact = false;  ///< whether the p-value is exact
};

/// Compares a against b pair by pair (a[i] and b[i] come from the same trial).
///   keep the pairs with neither value NaN;  d_i = a_i − b_i
///   mean_diff, ci95 from the d_i as in summarize();
///   win_rate = (#{a_i better than b_i} + ½ #{a_i = b_i}) / n,
///     "better" being a_i < b_i for Better::Lower and a_i > b_i for Better::Higher;
///   wilcoxon_* = wilcoxon_signed_rank(d).
/// Values are expected finite; an infinite value (a diverged trial that the caller did not
/// filter) still ranks as a loss or win, but makes mean_diff and ci95 infinite or NaN.
/// Throws std::invalid_argument when a and b differ in length.
PairedComparison compare_paired(const std::vector<double>& a, const std::vector<double>& b,
                                Better better);

/// The paired ratio a/b of a positive metric (an RMSE) over the same trials, on the log
/// scale, against a practical-significance margin δ: the interval [1/(1 + δ), 1 + δ] of ratios
/// that count as no practical difference (≈ 1 ± δ; symmetric in log, so that the verdict of
/// b against a mirrors that of a against b: [0.952, 1.05] for δ = 0.05).
struct RatioComparison {
  std::int64_t n = 0;  ///< pairs used: both values finite and > 0
  /// exp(mean_i ln(a_i/b_i)), the geometric mean of the paired ratios; NaN when n = 0.
  double ratio = std::numeric_limits<double>::quiet_NaN();
  /// Its 95 % CI, exp(m ± t_{0.975, n−1} s/√n) with m, s the mean and sd of ln(a_i/b_i);
  /// NaN when n < 2.
  double lo = std::numeric_limits<double>::quiet_NaN(), hi = lo;
  /// TOST for equivalence within the margin (two one-sided t-tests on ln(a_i/b_i)):
  /// max(P(T ≥ (m + ln(1 + δ))/se), P(T ≤ (m − ln(1 + δ))/se)), T ~ t_{n−1}, se = s/√n;
  /// with s = 0 it is 0 inside the margin and 1 outside. tost_p < 0.025 exactly when the 95 %
  /// CI lies inside [1/(1 + δ), 1 + δ]. NaN when n < 2.
  double tost_p = std::numeric_limits<double>::quiet_NaN();
};

/// Compares a against b by their paired ratios (a[i] and b[i] from the same trial); pairs with
/// a value that is NaN, infinite or <= 0 are dropped. `margin` is δ, 0 < δ < 1. Throws
/// std::invalid_argument when a and b differ in length or δ is outside (0, 1).
RatioComparison compare_ratio(const std::vector<double>& a, const std::vector<double>& b,
                              double margin);

/// The three verdicts of a against b with a margin (and Undefined without a CI):
///   Better        the 95 % CI of the ratio lies entirely beyond the margin on a's side
///                 (below 1/(1 + δ) for a metric where lower is better), the family-adjusted
///                 p is below α, and a wins more than half of the pairs;
///   Worse         the mirror case;
///   Equivalent    the CI lies inside [1/(1 + δ), 1 + δ] (TOST at 2.5 % per side);
///   Inconclusive  neither: the CI reaches across an edge of the margin, so the data show
///                 neither a difference beyond it nor one within it (a significant difference
///                 smaller than the margin, or noise).
enum class MarginVerdict { Better, Worse, Equivalent, Inconclusive, Undefined };

MarginVerdict margin_verdict(const RatioComparison& ratio, double adjusted_p, double win_rate,
                             double margin, double alpha, Better better);

/// Holm's step-down adjustment of a family of p-values (R's p.adjust(p, "holm")): with the
/// m non-NaN p-values sorted ascending, p_(1) <= … <= p_(m),
///   adjusted p_(i) = min(1, max_{j <= i} (m − j + 1) p_(j)),
/// returned in the input's order; NaN entries stay NaN and do not count in m (as R drops NA).
/// It controls the family-wise error rate at the nominal level under any dependence.
std::vector<double> holm_adjust(const std::vector<double>& p);

/// Streaming count, mean and variance in one pass (Welford's update), mergeable across
/// threads (Chan, Golub & LeVeque's pairwise combination):
///   add(x):    n ← n + 1;  δ = x − mean;  mean ← mean + δ/n;  M2 ← M2 + δ (x − mean)
///   merge(o):  n = n_a + n_b;  δ = mean_b − mean_a;  mean = mean_a + δ n_b / n;
///              M2 = M2_a + M2_b + δ² n_a n_b / n
/// Merging partial accumulators equals sequential accumulation up to rounding; for
/// bit-identical results across thread counts merge them in a fixed order (DESIGN.md §8).
/// Not synchronized: one object per thread.
class RunningMoments {
 public:
  void add(double x);
  void merge(const RunningMoments& other);

  std::int64_t n() const { return n_; }
  /// Mean of the values added; NaN when n = 0.
  double mean() const;
  /// Sample variance, M2 / (n − 1); NaN when n < 2.
  double variance() const;
  /// √variance(); NaN when n < 2.
  double stddev() const;

 private:
  std::int64_t n_ = 0;
  double mean_ = 0;
  double m2_ = 0;  // Σ (x − mean)²
};

/// Half-width of the 95 % confidence interval of the mean of the values added,
/// t_{0.975, n−1} · stddev / √n (Student t quantile); NaN when n < 2. The CI of summarize(),
/// compare_paired() and the report's running Monte Carlo band.
double ci95_half_width(const RunningMoments& moments);

/// Where a curve of differences d(x) (one estimator's metric minus another's, per sweep
/// point) crosses zero, i.e. where the ranking of the two flips.
struct Crossing {
  double at = 0;  ///< the zero of the linearly interpolated d (in log x on a log axis)
  /// The bracket: the nearest points below and above the crossing at which the 95 % CI of
  /// the difference (d ± half_width) excludes zero — the ranking is established there, so the
  /// flip lies in between. An end without such a point is the curve's end, marked open.
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
  bool negative_below =
      false;  ///< d < 0 below the crossing (a better there, for "lower is better")
};

/// The sign changes of d over x (strictly increasing). Points whose d or half-width is not
/// finite are skipped. A d that is exactly 0 at a point between opposite signs puts the
/// crossing at that point. `log_x` interpolates in log x (x > 0).
std::vector<Crossing> find_crossings(const std::vector<double>& x, const std::vector<double>& d,
                                     const std::vector<double>& half_width, bool log_x);

}  // namespace hinfmc::statistics
