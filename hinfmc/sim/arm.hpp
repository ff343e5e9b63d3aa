#pragma once
// The 2-link planar arm in the vertical plane, modelled in Simbody.
//
// State x = [θ1, θ̇1, θ2, θ̇2]ᵀ (DESIGN.md §1): θ1 is measured from the downward vertical,
// θ2 is the angle of link 2 relative to link 1, both positive counter-clockwise.
// Input τ = [τ1, τ2]ᵀ are the joint torques (N·m). Gravity acts along −y.
//
// Dynamics (what Simbody integrates):  M(q) q̈ + b(q, q̇) = τ,
//   b = Coriolis/centrifugal + gravity + viscous friction D q̇.
//
// Simbody headers are kept out of this header on purpose: they must be compiled without
// NDEBUG (DESIGN.md §4), and only sim/*.cpp pay that price.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>

namespace hinfmc::sim {

using Vector2d = Eigen::Vector2d;
using Vector4d = Eigen::Vector4d;
using Matrix2d = Eigen::Matrix2d;
using Matrix4d = Eigen::Matrix4d;
using Matrix42d = Eigen::Matrix<double, 4, 2>;

/// Physical parameters of the arm. The defaults are the documented nominal arm
/// (examples/arm.toml carries the same numbers): a light lab manipulator with 0.5 m and
/// 0.4 m aluminium-like links, thin-rod inertias m·l²/12, and a 0.5 kg tool payload.
struct ArmParameters {
  std::array<double, 2> link_mass{2.0, 1.5};    ///< kg
  std::array<double, 2> link_length{0.5, 0.4};  ///< m, joint to next joint (or tip)
  std::array<double, 2> com{0.25, 0.2};         ///< m, joint to the link's centre of mass
  std::array<double, 2> inertia_about_com{2.0 * 0.5 * 0.5 / 12.0,
                                          1.5 * 0.4 * 0.4 / 12.0};  ///< kg·m², about z
  std::array<double, 2> friction{0.2, 0.1};  ///< N·m·s/rad, viscous, per joint
  double payload = 0.5;                      ///< kg, point mass at the tip of link 2
  double gravity = 9.81;                     ///< m/s², magnitude, acting along −y

  /// Throws std::invalid_argument naming the first offending field ("arm.payload = -1:
  /// must be >= 0") when a value is non-finite or physically impossible.
  void validate() const;
};

/// Linearization of ẋ = f(x, τ) at rest (q̇ = 0) at configuration q under the
/// gravity-compensating torque τ* (so that f(x*, τ*) = 0): A = ∂f/∂x, B = ∂f/∂τ.
struct Linearization {
  Vector2d q;    ///< rad
  Vector2d tau;  ///< N·m, gravity-compensating torque at q
  Matrix4d A;
  Matrix42d B;
};

/// Integrators offered for simulation over fixed sample intervals.
///   RungeKutta4   classical fixed-step RK4, `steps_per_sample` steps per interval, with q̈
///                 from Simbody's operators (position and velocity kinematics, the residual
///                 force, M⁻¹) instead of a full realization: 4 q̈ per step, no error
///                 control and no per-interval re-initialization. The default (issue 15:
///                 its metrics agree with RK-Merson at 10⁻¹⁰ to 10⁻⁵ relative).
///   the others    Simbody's own error-controlled (or, for SemiExplicitEuler2, adaptive)
///                 TimeStepper integrators at `accuracy`, re-initialized at every interval
///                 because the held torque changes there.
enum class Integrator {
  RungeKuttaMerson,
  RungeKutta3,
  RungeKuttaFeldberg,
  SemiExplicitEuler2,
  RungeKutta4
};

/// Parses "rk4", "rk-merson", "rk3", "rk-feldberg", "semi-explicit-euler2"; throws
/// std::invalid_argument otherwise.
Integrator parse_integrator(const std::string& name);
std::string to_string(Integrator integrator);
/// "rk4, rk-merson, rk3, rk-feldberg or semi-explicit-euler2", for error messages.
std::string integrator_choices();

struct SimulationOptions {
  Integrator integrator = Integrator::RungeKutta4;
  /// Simbody's relative accuracy per step (its error-controlled integrators; rk4 has none).
  double accuracy = 1e-6;
  int steps_per_sample = 1;  ///< rk4: fixed steps per sample interval
};

/// The Simbody model of the arm plus its working States (one for realizations and Simbody's
/// integrators, one for the operator route of rk4).
///
/// Thread safety: an Arm is NOT safe to share between threads — every call writes its
/// private SimTK::States, and Simbody's System itself cannot be shared (DESIGN.md §4).
/// The contract is one Arm per thread: construct one inside each OpenMP thread (or one
/// per worker slot) and keep it for that thread's trials. Distinct Arm objects share
/// nothing, so they may be used concurrently, and an Arm gives bit-identical results
/// whichever thread uses it.
class Arm {
 public:
  explicit Arm(const ArmParameters& parameters = {});
  ~Arm();
  Arm(Arm&&) noexcept;
  Arm& operator=(Arm&&) noexcept;
  Arm(const Arm&) = delete;
  Arm& operator=(const Arm&) = delete;

  const ArmParameters& parameters() const;
  /// Replaces all parameters (validated). Rebuilds the model topology (~65 µs); any
  /// simulation in progress is ended.
  void set_parameters(const ArmParameters& parameters);
  /// Shorthand for set_parameters with only the payload changed.
  void set_payload(double payload_kg);

  /// ẋ = f(x, τ), evaluated by Simbody at the given state without integrating.
  Vector4d derivative(const Vector4d& x, const Vector2d& tau);
  /// q̈ of ẋ = f(x, τ) from Simbody's operators, without realizing the System's stages
  /// (what rk4 steps with): position and velocity kinematics, the residual force and
  /// M⁻¹(τ − D q̇ − c(q, q̇) − g(q)); equals derivative()'s q̈ to rounding. About half a
  /// derivative()'s cost (~4 µs on an idle core; the kinematics are reused when q, u repeat).
  Vector2d accelerations(const Vector4d& x, const Vector2d& tau);
  /// Joint-space mass matrix M(q).
  Matrix2d mass_matrix(const Vector2d& q);
  /// M(q)·a by Simbody's O(n) operator (no explicit M); reuses the position kinematics of
  /// the last accelerations() call at the same q.
  Vector2d mass_times(const Vector2d& q, const Vector2d& a);
  /// b(q, q̇) in M q̈ + b = τ: Coriolis/centrifugal, gravity and friction forces.
  Vector2d bias_forces(const Vector4d& x);
  /// The torque that holds the arm at rest at q (equals the gravity torque g(q)).
  Vector2d gravity_compensating_torque(const Vector2d& q);
  /// Kinetic plus gravitational potential energy (J); potential is zero at y = 0
  /// (the shoulder height).
  double energy(const Vector4d& x);

  /// A, B at rest at q under τ*, by 4th-order central differences of derivative()
  /// (step 1e-4 on angles, rates and torques; truncation error ~1e-13 for this arm).
  /// B is also exact in closed form (B = [0; M⁻¹] rows), which the tests check.
  Linearization linearize(const Vector2d& q);

  /// Starts a simulation at time t0 from state x with the chosen integrator (rk4 on the
  /// operators, or one of Simbody's). Throws std::invalid_argument for an accuracy outside
  /// (0, 1) (Simbody's integrators) or steps_per_sample < 1 (rk4).
  void start(const Vector4d& x, const SimulationOptions& options, double t0 = 0.0);
  /// Integrates over one sample interval of length dt with the generalized force
  /// `tau` held constant (zero-order hold) and returns the state at the end of it.
  /// Requires start() first.
  Vector4d advance(const Vector2d& tau, double dt);
  /// Time of the simulation (s).
  double time() const;
  /// Number of Simbody right-hand-side evaluations since start() (for benchmarks): full
  /// realizations for Simbody's integrators, accelerations() calls for rk4.
  long long realizations() const;

 private:
  struct Model;
  std::unique_ptr<Model> model_;
};

}  // namespace hinfmc::sim
