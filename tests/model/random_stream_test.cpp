// The seeded streams: a published known-answer vector, independence of keys, the moments
// of the uniform and normal transforms, and the noise classes built on them.
#include "hinfmc/model/random_stream.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <vector>

namespace hinfmc::study {
namespace {

TEST(RandomStream, MatchesRandom123KnownAnswerForPhilox4x64_10) {
  // Random123's kat_vectors: philox4x64 10, counter 0, key 0 →
  // 16554d9eca36314c db20fe9d672d0fdc d7e772cee186176b 7e68b68aec7ba23b.
  RandomStream stream(0, 0, static_cast<Stream>(0));
  EXPECT_EQ(stream.next_u64(), 0x16554d9eca36314cULL);
  EXPECT_EQ(stream.next_u64(), 0xdb20fe9d672d0fdcULL);
  EXPECT_EQ(stream.next_u64(), 0xd7e772cee186176bULL);
  EXPECT_EQ(stream.next_u64(), 0x7e68b68aec7ba23bULL);
}

TEST(RandomStream, SameKeyReplaysAndOtherKeysDiffer) {
  RandomStream a(42, 7, Stream::ProcessNoise), b(42, 7, Stream::ProcessNoise);
  RandomStream other_trial(42, 8, Stream::ProcessNoise), other_seed(43, 7, Stream::ProcessNoise);
  RandomStream other_stream(42, 7, Stream::MeasurementNoise);
  int equal_other = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    ASSERT_EQ(x, b.normal());
    const double t = other_trial.normal(), s = other_seed.normal(), m = other_stream.normal();
    equal_other += (x == t) + (x == s) + (x == m);
  }
  EXPECT_EQ(equal_other, 0);
}

TEST(RandomStream, UniformsAreUniform) {
  // Chi-squared goodness of fit over 20 bins at the 0.1 % level.
  RandomStream stream(1, 2, Stream::Payload);
  const int n = 200000, bins = 20;
  std::vector<int> counts(bins, 0);
  for (int i = 0; i < n; ++i) {
    const double u = stream.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ++counts[static_cast<int>(u * bins)];
  }
  double chi2 = 0;
  for (int c : counts) chi2 += (c - n / double(bins)) * (c - n / double(bins)) / (n / double(bins));
  const boost::math::chi_squared law(bins - 1);
  EXPECT_LT(chi2, boost::math::quantile(law, 0.999));
}

TEST(RandomStream, NormalsHaveStandardMomentsAndTails) {
  RandomStream stream(3, 4, Stream::DeltaA);
  const int n = 400000;
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond_2 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = stream.normal();
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
    beyond_2 += std::abs(z) > 2;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean, kurtosis = sum4 / n;
  EXPECT_NEAR(mean, 0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(var, 1, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(kurtosis, 3, 5 * std::sqrt(96.0 / n));
  const double p_tail = 2 * boost::math::cdf(boost::math::complement(boost::math::normal(), 2.0));
  EXPECT_NEAR(beyond_2 / double(n), p_tail, 5 * std::sqrt(p_tail * (1 - p_tail) / n));
}

}  // namespace
}  // namespace hinfmc::study

// The noise classes of [noise]: 10⁶ unit draws ξ each, whose sample moments and tail
// fractions must match the class's definition (config/plant_settings.hpp) within a few
// standard errors of the estimate; the tail probabilities come from Boost.Math's laws.
namespace hinfmc::study {
namespace {

/// Raw sample moments of n draws and how many lay beyond ±c (the c they were drawn with).
struct Moments {
  double mean = 0, variance = 0, fourth = 0;  ///< E ξ, E ξ², E ξ⁴ (the mean is ~0)
  long tail = 0;
  long n = 0;
  double beyond() const { return static_cast<double>(tail) / static_cast<double>(n); }
};

Moments draw_moments(NoiseClass kind, const NoiseSettings& settings, double c, long n,
                     long* outliers = nullptr) {
  RandomStream stream(11, 5, Stream::MeasurementNoise);
  double sum = 0, sum2 = 0, sum4 = 0;
  Moments m;
  m.n = n;
  for (long i = 0; i < n; ++i) {
    bool contaminated = false;
    const double x = draw_noise(kind, settings, stream, &contaminated);
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    if (std::abs(x) > c) ++m.tail;
    if (outliers && contaminated) ++*outliers;
  }
  m.mean = sum / n;
  m.variance = sum2 / n;
  m.fourth = sum4 / n;
  return m;
}

constexpr long kDraws = 1000000;

TEST(NoiseClasses, StudentTHasUnitVarianceAndTheTailsOfItsLaw) {
  NoiseSettings s;
  s.nu = 5;  // finite fourth moment (9 at unit variance), so the variance's SE is √(8/n)
  const double scale = std::sqrt((s.nu - 2) / s.nu);
  const double c = 3.0;
  const Moments m = draw_moments(NoiseClass::StudentT, s, c, kDraws);
  EXPECT_NEAR(m.mean, 0.0, 5 * std::sqrt(1.0 / kDraws));
  EXPECT_NEAR(m.variance, 1.0, 5 * std::sqrt(8.0 / kDraws));
  // P(|ξ| > c) = 2 (1 − F_ν(c / scale)).
  const boost::math::students_t law(s.nu);
  const double p = 2 * boost::math::cdf(boost::math::complement(law, c / scale));
  EXPECT_NEAR(m.beyond(), p, 5 * std::sqrt(p * (1 - p) / kDraws));
  // Heavier than the normal's tail at the same variance (0.27 %).
  EXPECT_GT(m.beyond(),
            1.5 * 2 * boost::math::cdf(boost::math::complement(boost::math::normal(), c)));
  // ν = 3: infinite fourth moment, still the law's tail.
  s.nu = 3;
  const Moments heavy = draw_moments(NoiseClass::StudentT, s, c, kDraws);
  const double p3 = 2 * boost::math::cdf(boost::math::complement(boost::math::students_t(3.0),
                                                                 c / std::sqrt(1.0 / 3.0)));
  EXPECT_NEAR(heavy.beyond(), p3, 5 * std::sqrt(p3 * (1 - p3) / kDraws));
}

TEST(NoiseClasses, OutliersContaminateAtTheirRateWithTheirScale) {
  NoiseSettings s;
  s.outlier_rate = 0.05;
  s.outlier_scale = 10;
  long outliers = 0;
  const double c = 4.0;
  const Moments m = draw_moments(NoiseClass::Outliers, s, c, kDraws, &outliers);
  const double eps = s.outlier_rate, kappa = s.outlier_scale;
  const double rate = static_cast<double>(outliers) / kDraws;
  EXPECT_NEAR(rate, eps, 3 * std::sqrt(eps * (1 - eps) / kDraws));
  // Var ξ = 1 − ε + εκ²; E ξ⁴ = 3(1 − ε + εκ⁴), so the sample variance's SE is
  // √((E ξ⁴ − Var²)/n).
  const double variance = 1 - eps + eps * kappa * kappa;
  EXPECT_DOUBLE_EQ(s.variance(NoiseClass::Outliers), variance);
  const double fourth = 3 * (1 - eps + eps * kappa * kappa * kappa * kappa);
  EXPECT_NEAR(m.variance, variance, 5 * std::sqrt((fourth - variance * variance) / kDraws));
  EXPECT_NEAR(m.fourth, fourth, 0.1 * fourth);
  // P(|ξ| > c) = (1 − ε)·2Φ(−c) + ε·2Φ(−c/κ).
  const boost::math::normal z;
  const double p =
      (1 - eps) * 2 * boost::math::cdf(z, -c) + eps * 2 * boost::math::cdf(z, -c / kappa);
  EXPECT_NEAR(m.beyond(), p, 5 * std::sqrt(p * (1 - p) / kDraws));
  // ε = 0 is the normal, draw for draw (the uniform is still drawn first).
  s.outlier_rate = 0;
  long none = 0;
  draw_moments(NoiseClass::Outliers, s, c, 1000, &none);
  EXPECT_EQ(none, 0);
}

TEST(NoiseClasses, BoundedIsUniformWithinItsBound) {
  NoiseSettings s;  // b = √3: unit variance
  const Moments m = draw_moments(NoiseClass::Bounded, s, s.bound / 2, kDraws);
  EXPECT_DOUBLE_EQ(s.variance(NoiseClass::Bounded), 1.0);
  // Var ξ = b²/3 = 1, E ξ⁴ = b⁴/5 = 9/5.
  EXPECT_NEAR(m.mean, 0.0, 5 * std::sqrt(1.0 / kDraws));
  EXPECT_NEAR(m.variance, 1.0, 5 * std::sqrt((9.0 / 5 - 1) / kDraws));
  EXPECT_NEAR(m.fourth, 9.0 / 5, 0.01);
  EXPECT_NEAR(m.beyond(), 0.5, 5 * std::sqrt(0.25 / kDraws));
  s.bound = 0.25;
  const Moments narrow = draw_moments(NoiseClass::Bounded, s, 0.25, 100000);
  EXPECT_EQ(narrow.tail, 0);  // never beyond ±b
}

TEST(NoiseClasses, GaussianIsTheStreamsNormalAndLanesReplayEachStream) {
  NoiseSettings s;
  s.nu = 3.5;
  const std::array<std::uint64_t, sim::kLaneWidth> trials{{7, 9, 7, 12}};
  for (NoiseClass kind :
       {NoiseClass::Gaussian, NoiseClass::StudentT, NoiseClass::Outliers, NoiseClass::Bounded}) {
    NoiseLanes lanes(42, trials, Stream::ProcessNoise, kind, s);
    std::vector<RandomStream> alone;
    for (std::uint64_t t : trials) alone.emplace_back(42, t, Stream::ProcessNoise);
    for (int k = 0; k < 500; ++k) {
      const sim::Lanes xi = lanes.next();
      for (int l = 0; l < sim::kLaneWidth; ++l) {
        const double expected = kind == NoiseClass::Gaussian
                                    ? alone[static_cast<std::size_t>(l)].normal()
                                    : draw_noise(kind, s, alone[static_cast<std::size_t>(l)]);
        ASSERT_EQ(xi[l], expected) << kNoiseClassNames.name(kind) << " lane " << l << " draw " << k;
      }
    }
  }
}

}  // namespace
}  // namespace hinfmc::study
