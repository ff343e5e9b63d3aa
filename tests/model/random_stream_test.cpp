// The seeded streams: a published known-answer vector, independence of keys, and the
// moments of the uniform and normal transforms.
#include "hinfmc/model/random_stream.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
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
