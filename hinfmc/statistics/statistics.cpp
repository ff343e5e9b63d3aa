#include "hinfmc/statistics/statistics.hpp"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace hinfmc::statistics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Largest n for which the exact signed-rank distribution is used.
constexpr std::int64_t kExactWilcoxonMaxN = 50;

// Two-sided exact p-value of V = v for n untied ranks 1..n: counts of subset sums by
// c_k(s) = c_{k−1}(s) + c_{k−1}(s − k), then p = min(1, 2 · min(P(V ≤ v), P(V ≥ v))).
double exact_signed_rank_p(std::int64_t n, std::int64_t v) {
  const std::int64_t max_sum = n * (n + 1) / 2;
  std::vector<std::uint64_t> count(static_cast<std::size_t>(max_sum + 1), 0);
  count[0] = 1;
  for (std::int64_t k = 1; k <= n; ++k) {
    const std::int64_t top = k * (k + 1) / 2;
    for (std::int64_t s = top; s >= k; --s)
      count[static_cast<std::size_t>(s)] += count[static_cast<std::size_t>(s - k)];
  }
  std::uint64_t at_most = 0;  // #{subsets with sum ≤ v}
  for (std::int64_t s = 0; s <= v; ++s) at_most += count[static_cast<std::size_t>(s)];
  const std::uint64_t total = std::uint64_t{1} << n;
  const std::uint64_t at_least = total - at_most + count[static_cast<std::size_t>(v)];
  const double smaller_tail =
      std::ldexp(static_cast<double>(std::min(at_most, at_least)), -static_cast<int>(n));
  return std::min(1.0, 2.0 * smaller_tail);
}

}  // namespace

namespace {

/// Student's t 0.975 quantile for `n` values (n − 1 degrees of freedom). A summary asks for
/// the same few n in every one of its cells (a sweep's 10⁵ of them), and the quantile is a
/// long-double incomplete-beta inversion: the first 4096 n are remembered, per thread (the
/// same value Boost computes each time; nothing is shared between threads).
double t_quantile_975(std::int64_t n) {
  const auto compute = [](std::int64_t count) {
    const boost::math::students_t_distribution<double> t(static_cast<double>(count - 1));
    return boost::math::quantile(t, 0.975);
  };
  constexpr std::int64_t kRemembered = 4096;
  if (n >= kRemembered) return compute(n);
  thread_local std::vector<double> remembered(kRemembered, kNaN);
  double& q = remembered[static_cast<std::size_t>(n)];
  if (std::isnan(q)) q = compute(n);
  return q;
}

}  // namespace

double ci95_half_width(const RunningMoments& moments) {
  if (moments.n() < 2) return kNaN;
  return t_quantile_975(static_cast<std::int64_t>(moments.n())) * moments.stddev() /
         std::sqrt(static_cast<double>(moments.n()));
}

void RunningMoments::add(double x) {
  ++n_;
  const double delta = x - mean_;
  mean_ += delta / static_cast<double>(n_);
  m2_ += delta * (x - mean_);
}

void RunningMoments::merge(const RunningMoments& other) {
  if (other.n_ == 0) return;
  if (n_ == 0) {
    *this = other;
    return;
  }
  const double n_a = static_cast<double>(n_);
  const double n_b = static_cast<double>(other.n_);
  const double n = n_a + n_b;
  const double delta = other.mean_ - mean_;
  mean_ += delta * n_b / n;
  m2_ += other.m2_ + delta * delta * n_a * n_b / n;
  n_ += other.n_;
}

double RunningMoments::mean() const {
  return n_ > 0 ? mean_ : kNaN;
}

double RunningMoments::variance() const {
  return n_ > 1 ? m2_ / static_cast<double>(n_ - 1) : kNaN;
}

double RunningMoments::stddev() const {
  return std::sqrt(variance());
}

double quantile_sorted(const std::vector<double>& sorted, double p) {
  if (!(p >= 0.0 && p <= 1.0))
    throw std::invalid_argument("quantile_sorted: p = " + std::to_string(p) +
                                ": must be in [0, 1]");
  if (sorted.empty()) return kNaN;
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const double floor_h = std::floor(h);
  const auto j = static_cast<std::size_t>(floor_h);
  if (j + 1 >= sorted.size()) return sorted.back();
  return sorted[j] + (h - floor_h) * (sorted[j + 1] - sorted[j]);
}

Summary summarize(std::vector<double> values) {
  Summary summary;
  summary.n = static_cast<std::int64_t>(values.size());
  if (values.empty()) return summary;
  std::sort(values.begin(), values.end());
  RunningMoments moments;
  for (const double x : values) moments.add(x);
  summary.mean = moments.mean();
  summary.std = moments.stddev();
  summary.ci95 = ci95_half_width(moments);
  summary.min = values.front();
  summary.p05 = quantile_sorted(values, 0.05);
  summary.median = quantile_sorted(values, 0.5);
  summary.p95 = quantile_sorted(values, 0.95);
  summary.max = values.back();
  return summary;
}

WilcoxonResult wilcoxon_signed_rank(const std::vector<double>& differences) {
  std::vector<double> d;
  d.reserve(differences.size());
  for (const double x : differences)
    if (!std::isnan(x) && x != 0.0) d.push_back(x);

  WilcoxonResult result;
  const auto n = static_cast<std::int64_t>(d.size());
  result.n_used = n;
  if (n == 0) return result;

  // Average ranks of |d| (1-based) and the tie term Σ (t³ − t) over groups of equal |d|.
  std::vector<std::size_t> order(d.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&d](std::size_t i, std::size_t j) { return std::fabs(d[i]) < std::fabs(d[j]); });
  double v = 0;
  double tie_term = 0;
  for (std::size_t first = 0; first < order.size();) {
    std::size_t last = first;
    while (last + 1 < order.size() && std::fabs(d[order[last + 1]]) == std::fabs(d[order[first]]))
      ++last;
    const double rank = 0.5 * static_cast<double>(first + last) + 1.0;
    for (std::size_t i = first; i <= last; ++i)
      if (d[order[i]] > 0) v += rank;
    const double t = static_cast<double>(last - first + 1);
    tie_term += t * t * t - t;
    first = last + 1;
  }
  result.statistic = v;

  if (n <= kExactWilcoxonMaxN && tie_term == 0) {
    result.exact = true;
    result.p_value = exact_signed_rank_p(n, static_cast<std::int64_t>(v));
    return result;
  }
  const double nd = static_cast<double>(n);
  const double mu = nd * (nd + 1) / 4;
  const double sigma = std::sqrt(nd * (nd + 1) * (2 * nd + 1) / 24 - tie_term / 48);
  const double centered = v - mu;
  const double correction = centered > 0 ? 0.5 : (centered < 0 ? -0.5 : 0.0);
  const double z = (centered - correction) / sigma;
  const boost::math::normal_distribution<double> standard_normal;
  result.p_value = 2 * std::min(boost::math::cdf(standard_normal, z),
                                boost::math::cdf(boost::math::complement(standard_normal, z)));
  return result;
}

PairedComparison compare_paired(const std::vector<double>& a, const std::vector<double>& b,
                                Better better) {
  if (a.size() != b.size())
    throw std::invalid_argument("compare_paired: a has " + std::to_string(a.size()) +
                                " values and b has " + std::to_string(b.size()) +
                                ": must be the same trials, pair by pair");
  std::vector<double> d;
  d.reserve(a.size());
  RunningMoments moments;
  double wins = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) continue;
    const bool a_better = better == Better::Lower ? a[i] < b[i] : a[i] > b[i];
    if (a_better)
      wins += 1.0;
    else if (a[i] == b[i])
      wins += 0.5;
    d.push_back(a[i] - b[i]);
    moments.add(d.back());
  }

  PairedComparison comparison;
  comparison.n = moments.n();
  if (comparison.n == 0) return comparison;
  comparison.mean_diff = moments.mean();
  comparison.ci95 = ci95_half_width(moments);
  comparison.win_rate = wins / static_cast<double>(comparison.n);
  const WilcoxonResult wilcoxon = wilcoxon_signed_rank(d);
  comparison.wilcoxon_p = wilcoxon.p_value;
  comparison.wilcoxon_statistic = wilcoxon.statistic;
  comparison.wilcoxon_n = wilcoxon.n_used;
  comparison.wilcoxon_exact = wilcoxon.exact;
  return comparison;
}

RatioComparison compare_ratio(const std::vector<double>& a, const std::vector<double>& b,
                              double margin) {
  if (a.size() != b.size())
    throw std::invalid_argument("compare_ratio: a has " + std::to_string(a.size()) +
                                " values and b has " + std::to_string(b.size()) +
                                ": must be the same trials, pair by pair");
  if (!(margin > 0 && margin < 1))
    throw std::invalid_argument("compare_ratio: margin " + std::to_string(margin) +
                                " outside (0, 1)");
  RunningMoments moments;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool usable = std::isfinite(a[i]) && std::isfinite(b[i]) && a[i] > 0 && b[i] > 0;
    if (usable) moments.add(std::log(a[i]) - std::log(b[i]));
  }
  RatioComparison r;
  r.n = moments.n();
  if (r.n == 0) return r;
  const double m = moments.mean();
  r.ratio = std::exp(m);
  if (r.n < 2) return r;
  const double half = ci95_half_width(moments);
  r.lo = std::exp(m - half);
  r.hi = std::exp(m + half);
  // Symmetric on the log scale, so that b/a is judged as the mirror of a/b.
  const double high = std::log1p(margin), low = -high;
  const double se = moments.stddev() / std::sqrt(static_cast<double>(r.n));
  if (!(se > 0)) {
    r.tost_p = m > low && m < high ? 0.0 : 1.0;
    return r;
  }
  const boost::math::students_t t(static_cast<double>(r.n - 1));
  const double p_low = boost::math::cdf(boost::math::complement(t, (m - low) / se));
  const double p_high = boost::math::cdf(t, (m - high) / se);
  r.tost_p = std::max(p_low, p_high);
  return r;
}

MarginVerdict margin_verdict(const RatioComparison& ratio, double adjusted_p, double win_rate,
                             double margin, double alpha, Better better) {
  if (!(std::isfinite(ratio.lo) && std::isfinite(ratio.hi))) return MarginVerdict::Undefined;
  const double upper = 1 + margin, lower = 1 / upper;
  if (ratio.lo > lower && ratio.hi < upper) return MarginVerdict::Equivalent;
  const bool significant = adjusted_p < alpha;
  const bool a_lower = ratio.hi < lower;
  const bool a_higher = ratio.lo > upper;
  const bool a_better_by_ratio = better == Better::Lower ? a_lower : a_higher;
  const bool b_better_by_ratio = better == Better::Lower ? a_higher : a_lower;
  if (significant && a_better_by_ratio && win_rate > 0.5) return MarginVerdict::Better;
  if (significant && b_better_by_ratio && win_rate < 0.5) return MarginVerdict::Worse;
  return MarginVerdict::Inconclusive;
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isnan(p[i])) order.push_back(i);
  // Stable, so equal p-values keep their input order (R's order() is stable too).
  std::stable_sort(order.begin(), order.end(),
                   [&p](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(p.size(), std::numeric_limits<double>::quiet_NaN());
  const double m = static_cast<double>(order.size());
  double running_max = 0;
  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    running_max = std::max(running_max, (m - static_cast<double>(rank)) * p[order[rank]]);
    adjusted[order[rank]] = std::min(1.0, running_max);
  }
  return adjusted;
}

std::vector<Crossing> find_crossings(const std::vector<double>& x, const std::vector<double>& d,
                                     const std::vector<double>& half_width, bool log_x) {
  std::vector<double> u, dd, hh, xx;  // the defined points; u on the interpolation axis
  for (std::size_t i = 0; i < x.size() && i < d.size() && i < half_width.size(); ++i)
    if (std::isfinite(d[i]) && std::isfinite(half_width[i]) && (!log_x || x[i] > 0)) {
      u.push_back(log_x ? std::log(x[i]) : x[i]);
      xx.push_back(x[i]);
      dd.push_back(d[i]);
      hh.push_back(half_width[i]);
    }
  const std::size_t n = u.size();
  auto significant = [&](std::size_t k) { return std::abs(dd[k]) > hh[k]; };
  std::vector<Crossing> crossings;
  std::size_t previous = n;  // the last point with d != 0
  for (std::size_t j = 0; j < n; ++j) {
    if (dd[j] == 0) continue;
    if (previous < n && (dd[previous] < 0) != (dd[j] < 0)) {
      Crossing c;
      c.negative_below = dd[previous] < 0;
      // A point in between at exactly 0 is the crossing; else the interpolated zero.
      const double at = j > previous + 1 ? u[previous + 1]
                                         : u[previous] + (u[j] - u[previous]) * dd[previous] /
                                                             (dd[previous] - dd[j]);
      c.at = log_x ? std::exp(at) : at;
      // The bracket: the nearest point below whose CI excludes zero, and the nearest above.
      c.lo_open = true;
      c.lo = xx.front();
      for (std::size_t k = previous + 1; k-- > 0;)
        if (significant(k)) {
          c.lo = xx[k];
          c.lo_open = false;
          break;
        }
      c.hi_open = true;
      c.hi = xx.back();
      for (std::size_t k = j; k < n; ++k)
        if (significant(k)) {
          c.hi = xx[k];
          c.hi_open = false;
          break;
        }
      crossings.push_back(c);
    }
    previous = j;
  }
  return crossings;
}

}  // namespace hinfmc::statistics
