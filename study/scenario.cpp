#include "study/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "study/errors.hpp"

namespace hinfmc::study {

Measurement parse_measurement(const std::string& text) {
  if (text == "full") return Measurement::Full;
  if (text == "angles") return Measurement::Angles;
  throw InputError("measure '" + text + "': expected full or angles");
}

std::string to_string(Measurement measurement) {
  return measurement == Measurement::Full ? "full" : "angles";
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
  auto fail = [this](const std::string& field, const std::string& expected) {
    throw InputError("scenario " + name + ": " + field + ": " + expected);
  };
  if (!(dt > 0 && dt <= 1)) fail("dt", "expected 0 < dt <= 1 s");
  if (!(duration >= dt && duration <= 1e5)) fail("duration", "expected dt <= T <= 1e5 s");
  if (!(process_noise >= 0 && std::isfinite(process_noise)))
    fail("process_noise", "expected a finite std >= 0");
  if (!(measurement_noise >= 0 && std::isfinite(measurement_noise)))
    fail("measurement_noise", "expected a finite std >= 0");
  if (!(burn_in >= 0 && burn_in < duration)) fail("burn_in", "expected 0 <= burn_in < T");
  if (!B.allFinite() || B.cols() < 1 || B.cols() > sim::kMaxInputs)
    fail("B", "expected a finite 4 x m matrix, 1 <= m <= 4");
  if (!x0.allFinite() || !x_hat0.allFinite()) fail("x0/x_hat0", "expected finite states");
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
