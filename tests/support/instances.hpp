// Seeded synthesis instances for the tests and benchmarks.
//
// The arm vertices are stand-ins with plausible magnitudes for a 2-link arm linearized at two
// operating points (x = [θ1, θ̇1, θ2, θ̇2]); the study layer replaces them with Simbody
// linearizations. Random vertices are A_i = A0 + spread·Δ_i with entries of A0 and Δ_i uniform
// in [−1, 1] (from std::mt19937_64 bits by our own formula), A0 shifted so that its rightmost
// eigenvalue has real part `rightmost` (> 0: unstable, < 0: stable).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cstdint>
#include <random>
#include <vector>

#include "hinfmc/synthesis/formulations.hpp"

namespace hinfmc::synthesis::testing {

inline std::vector<Eigen::MatrixXd> arm_vertices() {
  Eigen::MatrixXd A1(4, 4);
  Eigen::MatrixXd A2(4, 4);
  A1 << 0, 1, 0, 0, -24.6, -1.4, 6.5, 0.9, 0, 0, 0, 1, 30.1, 2.3, -40.2, -3.9;
  A2 << 0, 1, 0, 0, -19.8, -1.2, 5.1, 0.7, 0, 0, 0, 1, 26.4, 1.9, -33.5, -3.2;
  return {A1, A2};
}

inline Eigen::MatrixXd uniform_matrix(int rows, int cols, std::mt19937_64& generator) {
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      M(i, j) = 2.0 * (static_cast<double>(generator() >> 11) * 0x1.0p-53) - 1.0;
    }
  }
  return M;
}

inline std::vector<Eigen::MatrixXd> random_vertices(std::uint64_t seed, int n, int count,
                                                    double rightmost, double spread) {
  std::mt19937_64 generator(seed);
  Eigen::MatrixXd A0 = uniform_matrix(n, n, generator);
  const double current = Eigen::EigenSolver<Eigen::MatrixXd>(A0).eigenvalues().real().maxCoeff();
  A0 -= (current - rightmost) * Eigen::MatrixXd::Identity(n, n);
  std::vector<Eigen::MatrixXd> A;
  for (int i = 0; i < count; ++i) A.push_back(A0 + spread * uniform_matrix(n, n, generator));
  return A;
}

/// C = I (full state) or the first half of the states.
inline Eigen::MatrixXd output_matrix(int n, bool full_state) {
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  return full_state ? I : Eigen::MatrixXd(I.topRows(n / 2));
}

}  // namespace hinfmc::synthesis::testing
