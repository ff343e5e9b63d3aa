#pragma once
// Strict reading of TOML tables: every value is type- and range-checked with a message
// that names the file, the table and the key; keys nobody asked for are errors, so a typo
// in a campaign file is never silently ignored.
#include <toml++/toml.h>

#include <array>
#include <string>
#include <vector>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/name_table.hpp"

namespace hinfmc::study {

class TomlReader {
 public:
  /// `where` prefixes every message, e.g. "campaign.toml: [arm]".
  TomlReader(const toml::table& table, std::string where);

  bool has(const std::string& key) const;
  bool is_string(const std::string& key) const;
  double number(const std::string& key, double fallback);
  double number(const std::string& key);
  long long integer(const std::string& key, long long fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  std::array<double, 2> pair(const std::string& key, const std::array<double, 2>& fallback);
  std::vector<double> numbers(const std::string& key);
  /// A list of rows of equal, given length (e.g. operating points [[θ1, θ2], ...] or a
  /// matrix); `columns` = 0 accepts any common length.
  std::vector<std::vector<double>> rows(const std::string& key, std::size_t columns);
  /// An array; marks the key as used. Returns nullptr when absent; fails when not an array.
  const toml::array* array(const std::string& key);
  /// A sub-table; marks the key as used. Returns nullptr when absent.
  const toml::table* table(const std::string& key);

  /// Runs a settings struct's validate() and reports its InvalidSetting as this table's key
  /// (the field names of the settings structs are the file's keys).
  template <typename Validate>
  void validated(Validate&& validate) const {
    try {
      validate();
    } catch (const InvalidSetting& e) {
      fail(e.field, "expected " + e.expected);
    }
  }

  /// Throws InputError naming the first key that was present but never read.
  void reject_unknown_keys() const;

  /// "<where> <key> = <value>: <expected>" as an InputError.
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

  const std::string& where() const { return where_; }

 private:
  const toml::node* find(const std::string& key);
  double as_number(const toml::node& node, const std::string& key) const;

  const toml::table& table_;
  std::string where_;
  std::vector<std::string> used_;
};

/// Parses TOML text; `name` (a file name) labels the InputError thrown on a syntax error,
/// which carries the line and column.
toml::table parse_toml(const std::string& text, const std::string& name);

/// A string key naming one value of `table` (default: `fallback`); the file's key and the
/// table's choices in the message otherwise.
template <typename Enum, std::size_t N>
Enum read_choice(TomlReader& reader, const std::string& key, const NameTable<Enum, N>& table,
                 Enum fallback) {
  const std::string text = reader.string(key, table.name(fallback));
  if (const auto value = table.find(text)) return *value;
  reader.fail(key, "expected " + table.choices());
}

}  // namespace hinfmc::study
