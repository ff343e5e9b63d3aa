#pragma once
// Closed-form Euler–Lagrange model of the same arm as sim/arm.hpp, written from the
// textbook equations rather than from Simbody. It serves two purposes: an independent
// check of the Simbody model in the tests, and a cheap exact Jacobian.
//
// With link 2 and the tip payload lumped (m2' = m2 + mp, s2 = m2 c2 + mp l2 its first
// moment about joint 2, J2 = I2 + m2 c2² + mp l2² its inertia about joint 2) and
// J1 = I1 + m1 c1²:
//   M11 = J1 + J2 + m2' l1² + 2 s2 l1 cos θ2,  M12 = J2 + s2 l1 cos θ2,  M22 = J2
//   h = s2 l1 sin θ2:  c1 = −h(2 θ̇1 θ̇2 + θ̇2²),  c2 = h θ̇1²
//   g1 = g[(m1 c1 + m2' l1) sin θ1 + s2 sin(θ1 + θ2)],  g2 = g s2 sin(θ1 + θ2)
//   b = c + g + D q̇,  q̈ = M⁻¹(τ − b).
#include "hinfmc/sim/arm.hpp"

namespace hinfmc::sim {

class ClosedFormArm {
 public:
  explicit ClosedFormArm(const ArmParameters& parameters);

  Matrix2d mass_matrix(const Vector2d& q) const;
  Vector2d gravity_torque(const Vector2d& q) const;
  Vector2d bias_forces(const Vector4d& x) const;
  Vector4d derivative(const Vector4d& x, const Vector2d& tau) const;
  /// Exact A = ∂f/∂x and B = ∂f/∂τ at rest at q under τ* = g(q): at rest the Coriolis
  /// terms are quadratic in q̇ and drop out, so ∂q̈/∂q = −M⁻¹ ∂g/∂q, ∂q̈/∂q̇ = −M⁻¹ D.
  Linearization linearize_at_rest(const Vector2d& q) const;

 private:
  ArmParameters p_;
  double J1_, J2_, m2_lumped_, s2_;
};

}  // namespace hinfmc::sim
