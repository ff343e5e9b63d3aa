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
  if (!(process_noise >= 0 && std::isfinite(process_noise)))
    fail("process_noise", process_noise, "a finite std >= 0");
  if (!(measurement_noise >= 0 && std::isfinite(measurement_noise)))
    fail("measurement_noise", measurement_noise, "a finite std >= 0");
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
