#pragma once
// NameTable: the spellings of an enum's values, declared once beside the enum, for parsing,
// writing and listing the choices in messages.
//
// Thread safety: immutable; every member is pure.
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

template <typename Enum, std::size_t N>
class NameTable {
 public:
  struct Entry {
    Enum value;
    const char* name;
  };
  constexpr explicit NameTable(std::array<Entry, N> entries) : entries_(entries) {}

  /// The spelling of `value`; std::logic_error when the table lacks it (a programming error).
  const char* name(Enum value) const {
    for (const Entry& e : entries_)
      if (e.value == value) return e.name;
    throw std::logic_error("NameTable: a value without a name");
  }
  std::optional<Enum> find(const std::string& text) const {
    for (const Entry& e : entries_)
      if (text == e.name) return e.value;
    return std::nullopt;
  }
  /// The value named `text`; InvalidSetting(field, text, "a or b") otherwise.
  Enum parse(const std::string& text, const std::string& field) const {
    if (const auto value = find(text)) return *value;
    throw InvalidSetting(field, text, choices());
  }
  /// Every spelling, in table order.
  std::vector<std::string> names() const {
    std::vector<std::string> all;
    for (const Entry& e : entries_) all.push_back(e.name);
    return all;
  }
  /// "a, b or c".
  std::string choices() const {
    std::string text;
    for (std::size_t i = 0; i < N; ++i)
      text += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + entries_[i].name;
    return text;
  }

 private:
  std::array<Entry, N> entries_;
};

}  // namespace hinfmc::study
