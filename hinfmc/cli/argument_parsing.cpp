#include "hinfmc/cli/argument_parsing.hpp"

#include <cctype>
#include <cmath>
#include <sstream>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

/// Digits only, after one leading '-' where `negative_allowed`: what a number given on the
/// command line must look like. std::sto* alone would also take leading blanks and a '+'
/// (and std::stoull wraps " -5" to 2^64 − 5).
bool plain_integer(const std::string& text, bool negative_allowed) {
  std::size_t first = negative_allowed && !text.empty() && text[0] == '-' ? 1 : 0;
  if (first == text.size()) return false;
  for (std::size_t i = first; i < text.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return false;
  return true;
}

}  // namespace

double parse_real(const std::string& text, const std::string& option, double minimum) {
  std::size_t used = 0;
  double value = 0;
  try {
    // No leading blank or '+': the text is the number, as for the integers.
    if (!text.empty() && !std::isspace(static_cast<unsigned char>(text[0])) && text[0] != '+')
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
    if (plain_integer(text, minimum < 0)) value = std::stoll(text, &used, 10);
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
    if (plain_integer(text, false)) value = std::stoull(text, &used, 10);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw InputError(option + " '" + text + "': expected an integer in [0, 2^64)");
  return value;
}

}  // namespace hinfmc::cli
