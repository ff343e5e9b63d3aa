#include "hinfmc/synthesis/lipschitz.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hinfmc::synthesis {
namespace {

// SplitMix64 (Steele, Lea, Flood 2014): a counter hashed by a fixed mixing function.
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double spectral_norm(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues()(0);
}

void check_domain(const BoxDomain& domain) {
  if (domain.lower.size() == 0 || domain.lower.size() != domain.upper.size()) {
    throw std::invalid_argument("BoxDomain: lower and upper must have the same nonzero size");
  }
  if ((domain.upper.array() < domain.lower.array()).any()) {
    throw std::invalid_argument("BoxDomain: upper must be >= lower in every coordinate");
  }
}

}  // namespace

std::vector<Eigen::VectorXd> sample_box(const BoxDomain& domain, const Sampling& sampling) {
  check_domain(domain);
  const Eigen::Index n = domain.lower.size();
  const Eigen::VectorXd width = domain.upper - domain.lower;
  std::vector<Eigen::VectorXd> points;
  if (sampling.scheme == Sampling::Scheme::Random) {
    if (sampling.samples < 1) throw std::invalid_argument("Sampling: samples must be >= 1");
    std::uint64_t state = sampling.seed;
    for (int s = 0; s < sampling.samples; ++s) {
      Eigen::VectorXd x(n);
      for (Eigen::Index j = 0; j < n; ++j) {
        const double u = static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
        x(j) = domain.lower(j) + u * width(j);
      }
      points.push_back(std::move(x));
    }
    return points;
  }
  const int m = sampling.points_per_axis;
  if (m < 2) throw std::invalid_argument("Sampling: points_per_axis must be >= 2");
  std::vector<int> index(static_cast<size_t>(n), 0);
  for (;;) {
    Eigen::VectorXd x(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      x(j) = domain.lower(j) + width(j) * index[static_cast<size_t>(j)] / (m - 1);
    }
    points.push_back(std::move(x));
    Eigen::Index j = 0;
    while (j < n && ++index[static_cast<size_t>(j)] == m) index[static_cast<size_t>(j++)] = 0;
    if (j == n) break;
  }
  return points;
}

double lipschitz_pairwise(const VectorField& Phi, const BoxDomain& domain, const Sampling& sampling,
                          double epsilon) {
  const std::vector<Eigen::VectorXd> x = sample_box(domain, sampling);
  std::vector<Eigen::VectorXd> f;
  f.reserve(x.size());
  for (const Eigen::VectorXd& xi : x) f.push_back(Phi(xi));
  double L = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    for (size_t j = i + 1; j < x.size(); ++j) {
      L = std::max(L, (f[i] - f[j]).norm() / ((x[i] - x[j]).norm() + epsilon));
    }
  }
  return L;
}

double lipschitz_jacobian(const MatrixField& jacobian, const BoxDomain& domain,
                          const Sampling& sampling) {
  double L = 0.0;
  for (const Eigen::VectorXd& x : sample_box(domain, sampling)) {
    L = std::max(L, spectral_norm(jacobian(x)));
  }
  return L;
}

double lipschitz_jacobian(const VectorField& Phi, const BoxDomain& domain, const Sampling& sampling,
                          double h) {
  const MatrixField central_differences = [&](const Eigen::VectorXd& x) {
    Eigen::MatrixXd J;
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      const double step = h * std::max(1.0, std::abs(x(j)));
      Eigen::VectorXd plus = x;
      Eigen::VectorXd minus = x;
      plus(j) += step;
      minus(j) -= step;
      const Eigen::VectorXd column = (Phi(plus) - Phi(minus)) / (2.0 * step);
      if (J.size() == 0) J.resize(column.size(), x.size());
      J.col(j) = column;
    }
    return J;
  };
  return lipschitz_jacobian(central_differences, domain, sampling);
}

double uncertainty_bound_eq29(const MatrixField& A_of_x, const Eigen::MatrixXd& A0,
                              const BoxDomain& domain, const Sampling& sampling, double epsilon) {
  double L = 0.0;
  for (const Eigen::VectorXd& x : sample_box(domain, sampling)) {
    L = std::max(L, (A_of_x(x) - A0).norm() / (x.norm() + epsilon));
  }
  return L;
}

double uncertainty_bound_spectral(const MatrixField& A_of_parameter,
                                  const Eigen::MatrixXd& A_nominal, const BoxDomain& parameters,
                                  const Sampling& sampling) {
  double L = 0.0;
  for (const Eigen::VectorXd& theta : sample_box(parameters, sampling)) {
    L = std::max(L, spectral_norm(A_of_parameter(theta) - A_nominal));
  }
  return L;
}

}  // namespace hinfmc::synthesis
