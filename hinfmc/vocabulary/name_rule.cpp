#include "hinfmc/vocabulary/name_rule.hpp"

#include <cstdio>

namespace hinfmc::vocabulary {

namespace {

bool is_letter_or_digit(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
}

}  // namespace

bool is_valid_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameLength || !is_letter_or_digit(name.front()))
    return false;
  for (char c : name)
    if (!is_letter_or_digit(c) && c != '.' && c != '_' && c != '+' && c != '-') return false;
  return true;
}

std::string name_rule() {
  return "1 to " + std::to_string(kMaxNameLength) +
         " characters from A-Z a-z 0-9 . _ + -, starting with a letter or digit";
}

std::string printable(std::string_view text) {
  constexpr std::size_t kShown = 40;
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < kShown; ++i) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte < 0x20 || byte >= 0x7f || byte == '\\') {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      out += escaped;
    } else {
      out += text[i];
    }
  }
  if (text.size() > kShown) out += "...";
  return out;
}

}  // namespace hinfmc::vocabulary
