#include "hinfmc/config/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

Measurement parse_measurement(const std::string& text) {
  return kMeasurementNames.parse(text, "measure");
}

std::string to_string(Measurement measurement) {
  return kMeasurementNames.name(measurement);
}

sim::OutputMatrix output_matrix(Measurement measurement) {
  if (measurement == Measurement::Full) return sim::OutputMatrix::Identity(4, 4);
  sim::OutputMatrix C = sim::OutputMatrix::Zero(2, 4);
  C(0, 0) = 1;
  C(1, 2) = 1;
  return C;
}

int Scenario::steps() const {
  return static_cast<int>(std::lround(duration / dt));
}

sim::Input Scenario::input(double t) const {
  return sim::Input::Constant(B.cols(),
                              input_amplitude * std::sin(input_frequency * t + input_phase));
}

double Scenario::rho(double t) const {
  if (schedule == ScheduleKind::Constant) return std::clamp(rho_offset, 0.0, 1.0);
  return std::clamp(rho_offset + rho_amplitude * std::sin(rho_frequency * t), 0.0, 1.0);
}

void Scenario::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& expected) {
    throw InvalidSetting(field, setting_text(value), expected);
  };
  if (!(dt > 0 && dt <= 1)) fail("dt", dt, "0 < dt <= 1 s");
  if (!(duration >= dt && duration <= 1e5)) fail("duration", duration, "dt <= T <= 1e5 s");
  // N = round(T/Δt) is an int and every sample is simulated: bound it before it wraps.
  if (!(duration / dt <= kMaxSteps))
    fail("dt", dt, "a step giving at most 1e8 samples over T = " + setting_text(duration) + " s");
  // The filters' matched noise is (Δt σ_w)² and σ_v²: beyond 1e6 the square and its products
  // with the covariance leave double's range long before a trial could mean anything.
  if (!(process_noise >= 0 && process_noise <= kMaxNoise))
    fail("process_noise", process_noise, "a std within [0, 1e6]");
  // σ_v = 0 is a noise-free study, refused by Config::validate() where a filter inverts
  // R = σ_v² I; below 1e-12 (R < 1e-24) R is lost in the rounding of CPCᵀ, and at 1e-162
  // σ_v² underflows to 0 itself. The boundary runs (tests/config/config_test.cpp).
  if (!(measurement_noise == 0 ||
        (measurement_noise >= kMinMeasurementNoise && measurement_noise <= kMaxNoise)))
    fail("measurement_noise", measurement_noise,
         "0 or a std within [1e-12, 1e6] (R = σ_v² I must stay invertible in double)");
  // ρ weighs the two vertices as (1 − ρ, ρ): outside [0, 1] that is no point of the polytope
  // the observer is certified on.
  if (schedule == ScheduleKind::Constant && !(rho_offset >= 0 && rho_offset <= 1))
    fail("rho_offset", rho_offset,
         "0 <= ρ <= 1 with rho = \"constant\" (ρ outside [0, 1] leaves "
         "the polytope the observer is certified on)");
  if (schedule == ScheduleKind::Sine) {
    if (!(rho_offset >= 0 && rho_offset <= 1))
      fail("rho_offset", rho_offset,
           "0 <= rho_offset <= 1 (ρ outside [0, 1] leaves the polytope the observer is "
           "certified on)");
    if (!(rho_offset - std::abs(rho_amplitude) >= 0 && rho_offset + std::abs(rho_amplitude) <= 1))
      fail("rho_amplitude", rho_amplitude,
           "|rho_amplitude| <= min(rho_offset, 1 - rho_offset) = " +
               setting_text(std::min(rho_offset, 1 - rho_offset)) +
               " (ρ = offset ± amplitude outside [0, 1] leaves the polytope the observer is "
               "certified on)");
    if (!std::isfinite(rho_frequency)) fail("rho_frequency", rho_frequency, "a finite frequency");
  }
  if (!std::isfinite(phi_gain)) fail("phi_gain", phi_gain, "a finite gain");
  if (!B.allFinite() || B.cols() < 1 || B.cols() > sim::kMaxInputs)
    throw InvalidSetting("B", "a " + std::to_string(B.cols()) + "-column matrix",
                         "a finite 4 x m matrix, 1 <= m <= 4");
  if (!x0.allFinite()) throw InvalidSetting("x0", "a non-finite state", "finite numbers");
  if (!x_hat0.allFinite()) throw InvalidSetting("x_hat0", "a non-finite state", "finite numbers");
}

Scenario paper_scenario(int number) {
  Scenario scenario;
  if (number == 1) return scenario;
  scenario.name = "paper-2";
  scenario.B = sim::InputMatrix::Zero(4, 4);
  scenario.B.diagonal() << 1, 1, 0.05, 0.05;
  scenario.input_frequency = 4.0;
  return scenario;
}

Scenario find_scenario(const std::string& name, const std::vector<Scenario>& user) {
  if (name == "paper-1") return paper_scenario(1);
  if (name == "paper-2") return paper_scenario(2);
  for (const Scenario& scenario : user)
    if (scenario.name == name) return scenario;
  std::string known = "paper-1, paper-2";
  for (const Scenario& scenario : user) known += ", " + scenario.name;
  throw InvalidSetting("scenario", name, "one of " + known);
}

}  // namespace hinfmc::study
