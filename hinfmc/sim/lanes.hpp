#pragma once
// The lane vector of the batch kernels (sim/batch.hpp) and its arithmetic — a private
// header: include it only from the kernels' .cpp files, which the build compiles with its
// SIMD flags (sim/CMakeLists.txt). Values of type Lane never cross into other translation
// units by value (a 32-byte vector is passed in a register with AVX and in memory without).
//
// Every function here is elementwise and lane-independent: +, −, ×, ÷ and √ are IEEE-754
// (GCC's vector extension, contraction to FMA disabled by -ffp-contract=off), comparisons
// give masks and select() replaces branches, and the elementary functions are SLEEF's
// `cinz` variants ("C, no FMA"), deterministic across vector extensions.
#include <sleef.h>

#include <cstring>

#include "hinfmc/sim/lane_types.hpp"

#if defined(__AVX__)
#include <immintrin.h>
#else
#include <emmintrin.h>
#endif

namespace hinfmc::sim::lanes {

using Lane = double __attribute__((vector_size(32)));
using Mask = decltype(Lane{} < Lane{});  ///< a comparison's result: all bits set or none

inline Lane splat(double x) {
  return Lane{x, x, x, x};
}
inline Lane load(const Lanes& l) {
  Lane v;
  std::memcpy(&v, l.v, sizeof v);
  return v;
}
inline void store(Lanes& l, Lane v) {
  std::memcpy(l.v, &v, sizeof v);
}
/// m ? a : b per lane (m from a comparison: all bits set or none).
inline Lane select(Mask m, Lane a, Lane b) {
  return m ? a : b;
}

#if defined(__AVX__)
inline Lane sqrt(Lane x) {
  return _mm256_sqrt_pd(x);
}
inline Lane sin(Lane x) {
  return Sleef_cinz_sind4_u10avx(x);
}
inline Lane cos(Lane x) {
  return Sleef_cinz_cosd4_u10avx(x);
}
inline Lane log(Lane x) {
  return Sleef_cinz_logd4_u10avx(x);
}
inline Lane floor(Lane x) {
  return Sleef_floord4_avx(x);
}
inline void sincos(Lane x, Lane& s, Lane& c) {
  const Sleef___m256d_2 r = Sleef_cinz_sincosd4_u10avx(x);
  s = r.x;
  c = r.y;
}
#else
// SSE2: each half of the lane in one 128-bit register, by the SSE2 variants of the same
// cinz functions (bit-identical to the AVX ones).
namespace detail {
inline __m128d low(Lane x) {
  return __m128d{x[0], x[1]};
}
inline __m128d high(Lane x) {
  return __m128d{x[2], x[3]};
}
inline Lane join(__m128d a, __m128d b) {
  return Lane{a[0], a[1], b[0], b[1]};
}
}  // namespace detail
inline Lane sqrt(Lane x) {
  return detail::join(_mm_sqrt_pd(detail::low(x)), _mm_sqrt_pd(detail::high(x)));
}
inline Lane sin(Lane x) {
  return detail::join(Sleef_cinz_sind2_u10sse2(detail::low(x)),
                      Sleef_cinz_sind2_u10sse2(detail::high(x)));
}
inline Lane cos(Lane x) {
  return detail::join(Sleef_cinz_cosd2_u10sse2(detail::low(x)),
                      Sleef_cinz_cosd2_u10sse2(detail::high(x)));
}
inline Lane log(Lane x) {
  return detail::join(Sleef_cinz_logd2_u10sse2(detail::low(x)),
                      Sleef_cinz_logd2_u10sse2(detail::high(x)));
}
inline Lane floor(Lane x) {
  return detail::join(Sleef_floord2_sse2(detail::low(x)), Sleef_floord2_sse2(detail::high(x)));
}
inline void sincos(Lane x, Lane& s, Lane& c) {
  const Sleef___m128d_2 a = Sleef_cinz_sincosd2_u10sse2(detail::low(x));
  const Sleef___m128d_2 b = Sleef_cinz_sincosd2_u10sse2(detail::high(x));
  s = detail::join(a.x, b.x);
  c = detail::join(a.y, b.y);
}
#endif

/// Fixed-size matrices of lanes, row-major: m[i][j] holds entry (i, j) of every lane.
template <int R, int C>
struct Mat {
  Lane m[R][C];
};
template <int N>
using Vec = Mat<N, 1>;
using StateVec = Vec<kStates>;
using StateMat = Mat<kStates, kStates>;

inline StateVec load(const BatchState& x) {
  StateVec v;
  for (int j = 0; j < kStates; ++j) v.m[j][0] = load(x[static_cast<std::size_t>(j)]);
  return v;
}
inline void store(BatchState& x, const StateVec& v) {
  for (int j = 0; j < kStates; ++j) store(x[static_cast<std::size_t>(j)], v.m[j][0]);
}

/// An Eigen matrix in every lane.
template <int R, int C, typename Matrix>
Mat<R, C> splat(const Matrix& M) {
  Mat<R, C> out;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) out.m[i][j] = splat(M(i, j));
  return out;
}

template <int R, int K, int C>
Mat<R, C> operator*(const Mat<R, K>& a, const Mat<K, C>& b) {
  Mat<R, C> out;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) {
      Lane sum = a.m[i][0] * b.m[0][j];
      for (int k = 1; k < K; ++k) sum += a.m[i][k] * b.m[k][j];
      out.m[i][j] = sum;
    }
  return out;
}
template <int R, int C>
Mat<R, C> operator+(Mat<R, C> a, const Mat<R, C>& b) {
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) a.m[i][j] += b.m[i][j];
  return a;
}
template <int R, int C>
Mat<R, C> operator-(Mat<R, C> a, const Mat<R, C>& b) {
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) a.m[i][j] -= b.m[i][j];
  return a;
}
template <int R, int C>
Mat<R, C> operator*(Lane s, Mat<R, C> a) {
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) a.m[i][j] = s * a.m[i][j];
  return a;
}
template <int R, int C>
Mat<C, R> transpose(const Mat<R, C>& a) {
  Mat<C, R> out;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) out.m[j][i] = a.m[i][j];
  return out;
}
template <int N>
Mat<N, N> identity() {
  Mat<N, N> out;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) out.m[i][j] = splat(i == j ? 1.0 : 0.0);
  return out;
}
/// (M + Mᵀ)/2.
template <int N>
Mat<N, N> symmetrized(const Mat<N, N>& M) {
  Mat<N, N> out;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) out.m[i][j] = splat(0.5) * (M.m[i][j] + M.m[j][i]);
  return out;
}

}  // namespace hinfmc::sim::lanes
