#pragma once
// Strict parsing of numeric command-line values, shared by every subcommand: the whole text
// must be the number (no trailing characters), finite, and within range; otherwise an
// InputError names the option and what was expected ("--payload 'heavy': expected a finite
// number >= 0").
#include <cstdint>
#include <limits>
#include <string>

namespace hinfmc::cli {

double parse_real(const std::string& text, const std::string& option,
                  double minimum = -std::numeric_limits<double>::max());
std::int64_t parse_integer(const std::string& text, const std::string& option, std::int64_t minimum,
                           std::int64_t maximum);
/// A seed: an unsigned 64-bit integer written in decimal.
std::uint64_t parse_seed(const std::string& text, const std::string& option);

}  // namespace hinfmc::cli
