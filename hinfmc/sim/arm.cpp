#include "hinfmc/sim/arm.hpp"

#include <Simbody.h>

#include <array>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace hinfmc::sim {

namespace {

void require(bool ok, const std::string& field, double value, const char* expected) {
  if (ok) return;
  std::ostringstream message;
  message << field << " = " << value << ": " << expected;
  throw std::invalid_argument(message.str());
}

/// Link i's mass properties about its joint (the body origin): a link extends along −y of
/// its body frame, so at q = 0 it hangs straight down. Only I_zz matters for planar motion;
/// I_xx = I_zz and a small I_yy keep the 3-D inertia physically valid (thin rod along y).
SimTK::MassProperties link_mass_properties(double mass, double com, double inertia_zz,
                                           double payload, double payload_distance) {
  const SimTK::Vec3 com_position(0, -com, 0);
  SimTK::Inertia about_origin = SimTK::Inertia(inertia_zz, 1e-3 * inertia_zz, inertia_zz)
                                    .shiftFromMassCenter(-com_position, mass);
  SimTK::Vec3 first_moment = mass * com_position;
  double total_mass = mass;
  if (payload > 0) {
    const SimTK::Vec3 payload_position(0, -payload_distance, 0);
    about_origin += SimTK::Inertia::pointMassAt(payload_position, payload);
    first_moment += payload * payload_position;
    total_mass += payload;
  }
  return SimTK::MassProperties(total_mass, first_moment / total_mass, about_origin);
}

/// Bitwise equality (so −0 ≠ +0 and NaN = the same NaN): the cached kinematics are reused
/// only for exactly the values they were computed from.
bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

// The physical range the arm model is validated for: a bench-top to an industrial arm. Beyond
// it Simbody's inertia shifts lose every digit (a 1e16 kg payload on a 1e-2 kg m^2 link leaves
// a negative principal moment) and the dynamics span more decades than a double resolves.
void ArmParameters::validate() const {
  for (int i = 0; i < 2; ++i) {
    const std::string link = "[" + std::to_string(i) + "]";
    require(link_mass[i] >= 1e-3 && link_mass[i] <= 1e3, "arm.link_mass" + link, link_mass[i],
            "must be a link mass within [1e-3, 1e3] kg (the range the arm model is built for)");
    require(link_length[i] >= 1e-3 && link_length[i] <= 100, "arm.link_length" + link,
            link_length[i],
            "must be a link length within [1e-3, 100] m (the range the arm model is built for)");
    require(std::isfinite(com[i]) && com[i] >= 0 && com[i] <= link_length[i], "arm.com" + link,
            com[i], "must lie on the link, 0 <= com <= link_length");
    require(inertia_about_com[i] >= 1e-9 && inertia_about_com[i] <= 1e6,
            "arm.inertia_about_com" + link, inertia_about_com[i],
            "must be an inertia within [1e-9, 1e6] kg m^2 (the range the arm model is built for)");
    require(std::isfinite(friction[i]) && friction[i] >= 0, "arm.friction" + link, friction[i],
            "must be a finite viscous coefficient >= 0 N m s/rad");
  }
  require(payload >= 0 && payload <= 100, "arm.payload", payload,
          "must be a mass within [0, 100] kg (the range the arm model is built for)");
  require(std::isfinite(gravity) && gravity >= 0, "arm.gravity", gravity,
          "must be a finite acceleration >= 0 m/s^2");
}

Integrator parse_integrator(const std::string& name) {
  if (name == "rk4") return Integrator::RungeKutta4;
  if (name == "rk-merson") return Integrator::RungeKuttaMerson;
  if (name == "rk3") return Integrator::RungeKutta3;
  if (name == "rk-feldberg") return Integrator::RungeKuttaFeldberg;
  if (name == "semi-explicit-euler2") return Integrator::SemiExplicitEuler2;
  throw std::invalid_argument("integrator '" + name + "': expected " + integrator_choices());
}

std::string integrator_choices() {
  return "rk4, rk-merson, rk3, rk-feldberg or semi-explicit-euler2";
}

std::string to_string(Integrator integrator) {
  switch (integrator) {
    case Integrator::RungeKuttaMerson:
      return "rk-merson";
    case Integrator::RungeKutta3:
      return "rk3";
    case Integrator::RungeKuttaFeldberg:
      return "rk-feldberg";
    case Integrator::SemiExplicitEuler2:
      return "semi-explicit-euler2";
    case Integrator::RungeKutta4:
      return "rk4";
  }
  return "unknown";
}

/// Everything Simbody: the System (built once), its subsystems, the working State of
/// derivative() and Simbody's integrators, and the operator State of the rk4 route.
struct Arm::Model {
  ArmParameters parameters;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity{forces, matter, -SimTK::YAxis, 9.81};
  SimTK::Force::DiscreteForces joint_torques{forces, matter};
  SimTK::MobilizedBody::Pin link1;
  SimTK::MobilizedBody::Pin link2;
  SimTK::Force::MobilityLinearDamper friction1;
  SimTK::Force::MobilityLinearDamper friction2;
  SimTK::State state;
  std::unique_ptr<SimTK::Integrator> integrator;
  SimTK::Vector tau_buffer{2, 0.0};

  /// The operator route (accelerations(), rk4): its own State, realized to Instance once
  /// per topology, so that setting q and u invalidates nothing but the kinematics.
  SimTK::State operator_state;
  SimTK::Vector mobility_forces{2, 0.0};
  SimTK::Vector_<SimTK::SpatialVec> body_forces{3,
                                                SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0))};
  SimTK::Vector no_udot;  // empty: the residual at q̈ = 0
  SimTK::Vector residual{2, 0.0};
  SimTK::Vector udot{2, 0.0};
  SimTK::Vector ma{2, 0.0};
  /// Gravity m_b·g on each link at its mass centre (payload lumped into link 2): the force
  /// and the centre in the body frame, as Force::Gravity applies it.
  std::array<SimTK::Vec3, 2> weight;
  std::array<SimTK::Vec3, 2> mass_centre;

  /// rk4's simulation: the state and time at the last sample, and the step count.
  bool rk4_running = false;
  Vector4d rk4_x = Vector4d::Zero();
  double rk4_t = 0;
  int rk4_steps = 1;
  long long rk4_evaluations = 0;

  explicit Model(const ArmParameters& p)
      : parameters(p),
        link1(matter.Ground(), SimTK::Transform(),
              SimTK::Body::Rigid(
                  link_mass_properties(p.link_mass[0], p.com[0], p.inertia_about_com[0], 0, 0)),
              SimTK::Transform()),
        link2(link1, SimTK::Transform(SimTK::Vec3(0, -p.link_length[0], 0)),
              SimTK::Body::Rigid(link_mass_properties(
                  p.link_mass[1], p.com[1], p.inertia_about_com[1], p.payload, p.link_length[1])),
              SimTK::Transform()),
        friction1(forces, link1, SimTK::MobilizerUIndex(0), p.friction[0]),
        friction2(forces, link2, SimTK::MobilizerUIndex(0), p.friction[1]) {
    gravity.setDefaultMagnitude(p.gravity);
    rebuild();
  }

  void apply(const ArmParameters& p) {
    parameters = p;
    link1.setDefaultMassProperties(
        link_mass_properties(p.link_mass[0], p.com[0], p.inertia_about_com[0], 0, 0));
    link2.setDefaultMassProperties(link_mass_properties(
        p.link_mass[1], p.com[1], p.inertia_about_com[1], p.payload, p.link_length[1]));
    link2.setDefaultInboardFrame(SimTK::Transform(SimTK::Vec3(0, -p.link_length[0], 0)));
    friction1.setDefaultDamping(p.friction[0]);
    friction2.setDefaultDamping(p.friction[1]);
    gravity.setDefaultMagnitude(p.gravity);
    rebuild();
  }

  void rebuild() {
    integrator.reset();
    rk4_running = false;
    system.realizeTopology();
    state = system.getDefaultState();
    system.realizeModel(state);
    operator_state = state;
    system.realize(operator_state, SimTK::Stage::Instance);
    const SimTK::MobilizedBody* links[2] = {&link1, &link2};
    for (int i = 0; i < 2; ++i) {
      const SimTK::MassProperties& mp = links[i]->getBodyMassProperties(operator_state);
      weight[i] = SimTK::Vec3(0, -parameters.gravity * mp.getMass(), 0);
      mass_centre[i] = mp.getMassCenter();
    }
  }

  /// Sets q of the operator state and realizes its position kinematics (which Simbody
  /// computes when they are not valid: after a rebuild, or once q was written). An
  /// unchanged q is not written, so the kinematics (and the articulated-body inertias M⁻¹ uses)
  /// realized for it stay valid: the torque, the disturbance and RK4's first stage at a sample
  /// share one realization. Simbody recomputes exactly when q changes, so results do not depend on
  /// what was evaluated before.
  void set_position(double q1, double q2) {
    SimTK::State& s = operator_state;
    if (!same_bits(s.getQ()[0], q1) || !same_bits(s.getQ()[1], q2)) {
      s.updQ()[0] = q1;
      s.updQ()[1] = q2;
    }
    matter.realizePositionKinematics(s);
  }
  /// set_position plus u and the velocity kinematics, likewise written only on a change.
  void set_kinematics(const Vector4d& x) {
    set_position(x[0], x[2]);
    SimTK::State& s = operator_state;
    if (!same_bits(s.getU()[0], x[1]) || !same_bits(s.getU()[1], x[3])) {
      s.updU()[0] = x[1];
      s.updU()[1] = x[3];
    }
    matter.realizeVelocityKinematics(s);
  }

  /// q̈ = M⁻¹(τ − D q̇ + J_gᵀ(weights) − c(q, q̇)) at the kinematics set last: the residual
  /// force at q̈ = 0 is c − (applied forces), so M q̈ = −residual.
  Vector2d accelerations(const Vector4d& x, const Vector2d& tau) {
    const SimTK::State& s = operator_state;
    mobility_forces[0] = tau[0] - parameters.friction[0] * x[1];
    mobility_forces[1] = tau[1] - parameters.friction[1] * x[3];
    const SimTK::MobilizedBody* links[2] = {&link1, &link2};
    for (int i = 0; i < 2; ++i) {
      const SimTK::Vec3 arm_of_weight = links[i]->getBodyRotation(s) * mass_centre[i];
      body_forces[links[i]->getMobilizedBodyIndex()] =
          SimTK::SpatialVec(arm_of_weight % weight[i], weight[i]);
    }
    matter.calcResidualForceIgnoringConstraints(s, mobility_forces, body_forces, no_udot, residual);
    residual *= -1;
    matter.multiplyByMInv(s, residual, udot);
    ++rk4_evaluations;
    return Vector2d(udot[0], udot[1]);
  }

  Vector4d rate(const Vector4d& x, const Vector2d& tau) {
    set_kinematics(x);
    const Vector2d qdd = accelerations(x, tau);
    return Vector4d(x[1], qdd[0], x[3], qdd[1]);
  }

  /// Writes x and τ into the working state (q = [θ1, θ2], u = [θ̇1, θ̇2]).
  void set(SimTK::State& s, const Vector4d& x, const Vector2d& tau) {
    s.updQ()[0] = x[0];
    s.updQ()[1] = x[2];
    s.updU()[0] = x[1];
    s.updU()[1] = x[3];
    tau_buffer[0] = tau[0];
    tau_buffer[1] = tau[1];
    joint_torques.setAllMobilityForces(s, tau_buffer);
  }
};

Arm::Arm(const ArmParameters& parameters) {
  parameters.validate();
  model_ = std::make_unique<Model>(parameters);
}

Arm::~Arm() = default;
Arm::Arm(Arm&&) noexcept = default;
Arm& Arm::operator=(Arm&&) noexcept = default;

const ArmParameters& Arm::parameters() const {
  return model_->parameters;
}

void Arm::set_parameters(const ArmParameters& parameters) {
  parameters.validate();
  model_->apply(parameters);
}

void Arm::set_payload(double payload_kg) {
  ArmParameters changed = model_->parameters;
  changed.payload = payload_kg;
  set_parameters(changed);
}

Vector4d Arm::derivative(const Vector4d& x, const Vector2d& tau) {
  Model& m = *model_;
  m.set(m.state, x, tau);
  m.system.realize(m.state, SimTK::Stage::Acceleration);
  const SimTK::Vector& udot = m.state.getUDot();
  return Vector4d(x[1], udot[0], x[3], udot[1]);
}

Vector2d Arm::accelerations(const Vector4d& x, const Vector2d& tau) {
  model_->set_kinematics(x);
  return model_->accelerations(x, tau);
}

Vector2d Arm::mass_times(const Vector2d& q, const Vector2d& a) {
  Model& m = *model_;
  m.set_position(q[0], q[1]);
  m.udot[0] = a[0];
  m.udot[1] = a[1];
  m.matter.multiplyByM(m.operator_state, m.udot, m.ma);
  return Vector2d(m.ma[0], m.ma[1]);
}

Matrix2d Arm::mass_matrix(const Vector2d& q) {
  Model& m = *model_;
  m.set(m.state, Vector4d(q[0], 0, q[1], 0), Vector2d::Zero());
  m.system.realize(m.state, SimTK::Stage::Position);
  SimTK::Matrix M;
  m.matter.calcM(m.state, M);
  Matrix2d result;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) result(i, j) = M(i, j);
  return result;
}

Vector2d Arm::bias_forces(const Vector4d& x) {
  // With τ = 0, M q̈ = −b, so b = −M q̈ (Simbody's M·v in O(n) via calcMV).
  Model& m = *model_;
  m.set(m.state, x, Vector2d::Zero());
  m.system.realize(m.state, SimTK::Stage::Acceleration);
  SimTK::Vector Mudot;
  m.matter.multiplyByM(m.state, m.state.getUDot(), Mudot);
  return Vector2d(-Mudot[0], -Mudot[1]);
}

Vector2d Arm::gravity_compensating_torque(const Vector2d& q) {
  // At rest friction and Coriolis vanish, so b(q, 0) = g(q) is the holding torque.
  return bias_forces(Vector4d(q[0], 0, q[1], 0));
}

double Arm::energy(const Vector4d& x) {
  Model& m = *model_;
  m.set(m.state, x, Vector2d::Zero());
  m.system.realize(m.state, SimTK::Stage::Dynamics);
  return m.system.calcEnergy(m.state);
}

Linearization Arm::linearize(const Vector2d& q) {
  Linearization result;
  result.q = q;
  result.tau = gravity_compensating_torque(q);
  const Vector4d x_star(q[0], 0, q[1], 0);
  // 4th-order central difference: f' ≈ (−f(+2h) + 8 f(+h) − 8 f(−h) + f(−2h)) / 12h.
  const double h = 1e-4;
  auto central = [&](auto&& f_of_offset) {
    return Vector4d(
        (-f_of_offset(2 * h) + 8 * f_of_offset(h) - 8 * f_of_offset(-h) + f_of_offset(-2 * h)) /
        (12 * h));
  };
  for (int j = 0; j < 4; ++j) {
    result.A.col(j) = central([&](double offset) {
      Vector4d x = x_star;
      x[j] += offset;
      return derivative(x, result.tau);
    });
  }
  for (int j = 0; j < 2; ++j) {
    result.B.col(j) = central([&](double offset) {
      Vector2d tau = result.tau;
      tau[j] += offset;
      return derivative(x_star, tau);
    });
  }
  return result;
}

void Arm::start(const Vector4d& x, const SimulationOptions& options, double t0) {
  Model& m = *model_;
  m.integrator.reset();
  m.rk4_running = false;
  if (options.integrator == Integrator::RungeKutta4) {
    if (!(options.steps_per_sample >= 1))
      throw std::invalid_argument(
          "simulation steps_per_sample = " + std::to_string(options.steps_per_sample) +
          ": expected an integer >= 1");
    m.rk4_running = true;
    m.rk4_x = x;
    m.rk4_t = t0;
    m.rk4_steps = options.steps_per_sample;
    m.rk4_evaluations = 0;
    return;
  }
  // Checked before an integrator exists, so that a refused start leaves none behind.
  if (!(options.accuracy > 0 && options.accuracy < 1))
    throw std::invalid_argument("simulation accuracy = " + std::to_string(options.accuracy) +
                                ": expected a value in (0, 1)");
  switch (options.integrator) {
    case Integrator::RungeKutta4:
      break;
    case Integrator::RungeKuttaMerson:
      m.integrator = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(m.system);
      break;
    case Integrator::RungeKutta3:
      m.integrator = std::make_unique<SimTK::RungeKutta3Integrator>(m.system);
      break;
    case Integrator::RungeKuttaFeldberg:
      m.integrator = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(m.system);
      break;
    case Integrator::SemiExplicitEuler2:
      m.integrator = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(m.system);
      break;
  }
  m.integrator->setAccuracy(options.accuracy);
  // The torque changes at every sample boundary (zero-order hold), so the integrator must
  // stop exactly there rather than step past and interpolate back.
  m.integrator->setAllowInterpolation(false);
  SimTK::State initial = m.state;
  initial.setTime(t0);
  m.set(initial, x, Vector2d::Zero());
  m.integrator->initialize(initial);
}

Vector4d Arm::advance(const Vector2d& tau, double dt) {
  Model& m = *model_;
  if (m.rk4_running) {
    // Classical RK4 with τ held; the sample grid is the step grid, so nothing interpolates.
    const double h = dt / m.rk4_steps;
    Vector4d& x = m.rk4_x;
    for (int i = 0; i < m.rk4_steps; ++i) {
      const Vector4d k1 = m.rate(x, tau);
      const Vector4d k2 = m.rate(x + h / 2 * k1, tau);
      const Vector4d k3 = m.rate(x + h / 2 * k2, tau);
      const Vector4d k4 = m.rate(x + h * k3, tau);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    m.rk4_t += dt;
    return x;
  }
  if (!m.integrator) throw std::logic_error("Arm::advance called before Arm::start");
  SimTK::State& s = m.integrator->updAdvancedState();
  m.tau_buffer[0] = tau[0];
  m.tau_buffer[1] = tau[1];
  m.joint_torques.setAllMobilityForces(s, m.tau_buffer);
  // The torque is a discrete variable: tell the integrator its Dynamics stage changed.
  m.integrator->reinitialize(SimTK::Stage::Dynamics, false);
  const double t_end = s.getTime() + dt;  // advanced time == current time (no interpolation)
  while (m.integrator->getTime() < t_end - 1e-12 * std::max(1.0, std::abs(t_end))) {
    const auto result = m.integrator->stepTo(t_end);
    if (result == SimTK::Integrator::StartOfContinuousInterval) continue;
    if (result == SimTK::Integrator::EndOfSimulation)
      throw std::runtime_error("Simbody integrator ended the simulation unexpectedly");
  }
  const SimTK::State& out = m.integrator->getState();
  return Vector4d(out.getQ()[0], out.getU()[0], out.getQ()[1], out.getU()[1]);
}

double Arm::time() const {
  if (model_->rk4_running) return model_->rk4_t;
  if (!model_->integrator) return model_->state.getTime();
  return model_->integrator->getTime();
}

long long Arm::realizations() const {
  if (model_->rk4_running) return model_->rk4_evaluations;
  if (!model_->integrator) return 0;
  return model_->integrator->getNumRealizations();
}

}  // namespace hinfmc::sim
