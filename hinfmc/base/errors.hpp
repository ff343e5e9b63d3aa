#pragma once
// The failures the CLI maps to documented exit codes. Everything the user typed or
// supplied (options, files, values in them) that is wrong is an InputError (exit 2);
// a well-posed synthesis problem that has no certified solution is a SynthesisFailure
// (exit 3). Anything else — std::invalid_argument from sim/ or synthesis/ among them — is a
// programming error and is reported as an internal error (exit 1), never as bad input.
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "hinfmc/vocabulary/number_format.hpp"

namespace hinfmc::study {

/// Bad usage or bad input. The message names the input and what was expected, on one line.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A setting holds a value it does not accept. Thrown by the settings' validate() and by
/// look-ups of names; it names the setting (`field`, e.g. "campaign.trials" or "scenario")
/// and what was expected, not where the value came from: the caller that knows (the
/// configuration reader, the CLI) rethrows it with the file and table or the flag.
struct InvalidSetting : InputError {
  InvalidSetting(std::string field_name, std::string given, std::string what_was_expected)
      : InputError(field_name + " = " + given + ": expected " + what_was_expected),
        field(std::move(field_name)),
        value(std::move(given)),
        expected(std::move(what_was_expected)) {}
  /// "<origin> '<value>': expected <expected>", e.g. origin "--scenario".
  std::string for_origin(const std::string& origin) const {
    return origin + " '" + value + "': expected " + expected;
  }
  std::string field, value, expected;
};

/// A number as a message shows it ("-1", "0.005", "nan").
inline std::string setting_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

/// InvalidSetting for `key` unless `holds`: the one-line check of a settings validate().
inline void require_setting(bool holds, const std::string& key, double value,
                            const std::string& expected) {
  if (!holds) throw InvalidSetting(key, setting_text(value), expected);
}

/// Two numbers as a message shows them side by side: six digits each, or seventeen where six
/// would make two different numbers look alike ("dt = 0.01 differs from dt = 0.01").
inline std::pair<std::string, std::string> setting_texts(double a, double b) {
  std::pair<std::string, std::string> texts{setting_text(a), setting_text(b)};
  if (texts.first == texts.second && a != b)
    texts = {vocabulary::full_precision(a), vocabulary::full_precision(b)};
  return texts;
}

/// Rethrows an InvalidSetting of a part (e.g. "dt") as one of the whole ("synthesis.dt").
template <typename Validate>
void validate_part(const std::string& part, Validate&& validate) {
  try {
    validate();
  } catch (const InvalidSetting& e) {
    throw InvalidSetting(part + "." + e.field, e.value, e.expected);
  }
}

/// The LMI problem was solved honestly and has no certified solution (infeasible,
/// unbounded without normalization, or the solver failed); the message gives the reason.
struct SynthesisFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// `hinfmc regress` found values outside tolerance (exit 1); the report is already printed.
struct RegressionDrift : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The results database could not be written mid-run (disk full, read-only file system);
/// the blocks committed before are intact (exit 1).
struct StorageFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A campaign stopped by SIGINT/SIGTERM after committing its finished trials (exit 130).
/// what() is the line to print, or empty when the command printed it already.
struct Interrupted : std::runtime_error {
  explicit Interrupted(const std::string& message = "") : std::runtime_error(message) {}
};

}  // namespace hinfmc::study
