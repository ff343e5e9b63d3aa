#include "hinfmc/sim/arm_closed_form.hpp"

#include <Eigen/LU>
#include <cmath>

namespace hinfmc::sim {

ClosedFormArm::ClosedFormArm(const ArmParameters& parameters) : p_(parameters) {
  p_.validate();
  const double l2 = p_.link_length[1];
  J1_ = p_.inertia_about_com[0] + p_.link_mass[0] * p_.com[0] * p_.com[0];
  J2_ = p_.inertia_about_com[1] + p_.link_mass[1] * p_.com[1] * p_.com[1] + p_.payload * l2 * l2;
  m2_lumped_ = p_.link_mass[1] + p_.payload;
  s2_ = p_.link_mass[1] * p_.com[1] + p_.payload * l2;
}

Matrix2d ClosedFormArm::mass_matrix(const Vector2d& q) const {
  const double l1 = p_.link_length[0];
  const double coupling = s2_ * l1 * std::cos(q[1]);
  Matrix2d M;
  M(0, 0) = J1_ + J2_ + m2_lumped_ * l1 * l1 + 2 * coupling;
  M(0, 1) = M(1, 0) = J2_ + coupling;
  M(1, 1) = J2_;
  return M;
}

Vector2d ClosedFormArm::gravity_torque(const Vector2d& q) const {
  const double g = p_.gravity;
  const double first_moment_1 = p_.link_mass[0] * p_.com[0] + m2_lumped_ * p_.link_length[0];
  const double s12 = std::sin(q[0] + q[1]);
  return Vector2d(g * (first_moment_1 * std::sin(q[0]) + s2_ * s12), g * s2_ * s12);
}

Vector2d ClosedFormArm::bias_forces(const Vector4d& x) const {
  const double h = s2_ * p_.link_length[0] * std::sin(x[2]);
  const Vector2d coriolis(-h * (2 * x[1] * x[3] + x[3] * x[3]), h * x[1] * x[1]);
  const Vector2d friction(p_.friction[0] * x[1], p_.friction[1] * x[3]);
  return coriolis + gravity_torque(Vector2d(x[0], x[2])) + friction;
}

Vector4d ClosedFormArm::derivative(const Vector4d& x, const Vector2d& tau) const {
  const Vector2d qddot = mass_matrix(Vector2d(x[0], x[2])).inverse() * (tau - bias_forces(x));
  return Vector4d(x[1], qddot[0], x[3], qddot[1]);
}

Linearization ClosedFormArm::linearize_at_rest(const Vector2d& q) const {
  const double g = p_.gravity;
  const double first_moment_1 = p_.link_mass[0] * p_.com[0] + m2_lumped_ * p_.link_length[0];
  const double c12 = std::cos(q[0] + q[1]);
  Matrix2d dg_dq;
  dg_dq << g * (first_moment_1 * std::cos(q[0]) + s2_ * c12), g * s2_ * c12, g * s2_ * c12,
      g * s2_ * c12;
  const Matrix2d M_inv = mass_matrix(q).inverse();
  const Matrix2d d_qddot_dq = -M_inv * dg_dq;
  const Matrix2d d_qddot_dqdot =
      -M_inv * Eigen::Vector2d(p_.friction[0], p_.friction[1]).asDiagonal();

  Linearization result;
  result.q = q;
  result.tau = gravity_torque(q);
  result.A.setZero();
  result.B.setZero();
  result.A(0, 1) = 1;
  result.A(2, 3) = 1;
  const int acceleration_row[2] = {1, 3};
  const int angle_col[2] = {0, 2};
  const int rate_col[2] = {1, 3};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      result.A(acceleration_row[i], angle_col[j]) = d_qddot_dq(i, j);
      result.A(acceleration_row[i], rate_col[j]) = d_qddot_dqdot(i, j);
      result.B(acceleration_row[i], j) = M_inv(i, j);
    }
  }
  return result;
}

}  // namespace hinfmc::sim
