#include "cli/argument_parsing.hpp"

#include <cmath>
#include <sstream>

#include "study/errors.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

double parse_real(const std::string& text, const std::string& option, double minimum) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value) || value < minimum) {
    std::ostringstream expected;
    expected << "expected a finite number";
    if (minimum > -std::numeric_limits<double>::max()) expected << " >= " << minimum;
    throw InputError(option + " '" + text + "': " + expected.str());
  }
  return value;
}

std::int64_t parse_integer(const std::string& text, const std::string& option, std::int64_t minimum,
                           std::int64_t maximum) {
  std::size_t used = 0;
  long long value = 0;
  try {
    value = std::stoll(text, &used, 10);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || value < minimum || value > maximum)
    throw InputError(option + " '" + text + "': expected an integer " + std::to_string(minimum) +
                     ".." + std::to_string(maximum));
  return value;
}

std::uint64_t parse_seed(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  unsigned long long value = 0;
  try {
    if (!text.empty() && text[0] != '-' && text[0] != '+') value = std::stoull(text, &used, 10);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw InputError(option + " '" + text + "': expected an integer in [0, 2^64)");
  return value;
}

}  // namespace hinfmc::cli
