#pragma once
// The rule every user-given name obeys: campaign and scenario names from a configuration,
// and every name read back from a results database (plant, scenario, measurement, sweep
// keys). Names reach file names, gnuplot scripts, HTML and the shell commands hinfmc prints
// for a user to paste, so the set is closed: no space, quote, slash, backslash, control
// character or shell/gnuplot metacharacter can be in one. Checking where a name is read
// (the configuration reader, the database reader) means nothing downstream has to guess.
//
// Thread safety: pure functions.
#include <cstddef>
#include <string>
#include <string_view>

namespace hinfmc::vocabulary {

inline constexpr std::size_t kMaxNameLength = 64;

/// True when `name` is 1 to kMaxNameLength characters from A–Z a–z 0–9 . _ + -, the first
/// a letter or a digit.
bool is_valid_name(std::string_view name);

/// The rule in words, for messages: "1 to 64 characters from A-Z a-z 0-9 . _ + -, starting
/// with a letter or digit".
std::string name_rule();

/// `text` made printable inside a one-line message: at most 40 characters, each control
/// or non-ASCII byte shown as \xNN, so a hostile name cannot break the line it is named on.
std::string printable(std::string_view text);

}  // namespace hinfmc::vocabulary
