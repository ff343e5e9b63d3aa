#pragma once
// Strict parsing of numeric command-line values, shared by every subcommand: the whole text
// must be the number (no trailing characters), finite, and within range; otherwise an
// InputError names the option and what was expected ("--payload 'heavy': expected a finite
// number >= 0").
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::cli {

double parse_real(const std::string& text, const std::string& option,
                  double minimum = -std::numeric_limits<double>::max());
std::int64_t parse_integer(const std::string& text, const std::string& option, std::int64_t minimum,
                           std::int64_t maximum);
/// Runs `action`. An InvalidSetting of a field the command takes as a flag ("out" for
/// --out, ...) is reported as that flag: "--out '/proc/x': expected a writable directory".
template <typename Action>
auto naming_flags(std::initializer_list<const char*> flags, Action&& action) {
  try {
    return action();
  } catch (const study::InvalidSetting& error) {
    for (const char* flag : flags)
      if (error.field == flag) throw study::InputError(error.for_origin(std::string("--") + flag));
    throw;
  }
}

/// A seed: an unsigned 64-bit integer written in decimal.
std::uint64_t parse_seed(const std::string& text, const std::string& option);

}  // namespace hinfmc::cli
