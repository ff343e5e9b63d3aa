#include "hinfmc/base/toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

namespace {

std::string describe(const toml::node& node) {
  std::ostringstream out;
  if (node.is_table()) return "a table";
  if (node.is_array()) return "an array";
  if (node.is_string()) {
    out << '\'' << node.as_string()->get() << '\'';
    return out.str();
  }
  if (const auto* f = node.as_floating_point()) {
    // As written in TOML: a float keeps its point (3.0, not 3) and its digits (1e-300).
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.15g", f->get());
    std::string text = buffer;
    if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
    return text;
  }
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  return "a date/time";
}

}  // namespace

TomlReader::TomlReader(const toml::table& table, std::string where)
    : table_(table), where_(std::move(where)) {}

bool TomlReader::has(const std::string& key) const {
  return table_.contains(key);
}

bool TomlReader::is_string(const std::string& key) const {
  const toml::node* node = table_.get(key);
  return node && node->is_string();
}

const toml::node* TomlReader::find(const std::string& key) {
  used_.push_back(key);
  return table_.get(key);
}

void TomlReader::fail(const std::string& key, const std::string& expected) const {
  std::string shown;
  if (const toml::node* node = table_.get(key)) shown = " = " + describe(*node);
  throw InputError(where_ + " " + key + shown + ": " + expected);
}

double TomlReader::as_number(const toml::node& node, const std::string& key) const {
  double value;
  if (const auto* f = node.as_floating_point())
    value = f->get();
  else if (const auto* i = node.as_integer())
    value = static_cast<double>(i->get());
  else
    fail(key, "expected a number");
  if (!std::isfinite(value)) fail(key, "expected a finite number");
  return value;
}

double TomlReader::number(const std::string& key, double fallback) {
  const toml::node* node = find(key);
  return node ? as_number(*node, key) : fallback;
}

double TomlReader::number(const std::string& key) {
  const toml::node* node = find(key);
  if (!node) throw InputError(where_ + " " + key + ": missing, expected a number");
  return as_number(*node, key);
}

long long TomlReader::integer(const std::string& key, long long fallback) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  const auto* i = node->as_integer();
  if (!i) fail(key, "expected an integer");
  return i->get();
}

bool TomlReader::boolean(const std::string& key, bool fallback) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  const auto* b = node->as_boolean();
  if (!b) fail(key, "expected true or false");
  return b->get();
}

std::string TomlReader::string(const std::string& key, const std::string& fallback) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  const auto* s = node->as_string();
  if (!s) fail(key, "expected a string");
  return s->get();
}

std::vector<double> TomlReader::numbers(const std::string& key) {
  const toml::node* node = find(key);
  if (!node) throw InputError(where_ + " " + key + ": missing, expected an array of numbers");
  const auto* array = node->as_array();
  if (!array) fail(key, "expected an array of numbers");
  std::vector<double> values;
  for (const toml::node& element : *array) {
    if (!element.is_number()) fail(key, "expected an array of numbers");
    values.push_back(as_number(element, key));
  }
  return values;
}

std::array<double, 2> TomlReader::pair(const std::string& key,
                                       const std::array<double, 2>& fallback) {
  if (!has(key)) {
    used_.push_back(key);
    return fallback;
  }
  const std::vector<double> values = numbers(key);
  if (values.size() != 2) fail(key, "expected an array of 2 numbers (one per link)");
  return {values[0], values[1]};
}

std::vector<std::vector<double>> TomlReader::rows(const std::string& key, std::size_t columns) {
  const toml::node* node = find(key);
  if (!node) throw InputError(where_ + " " + key + ": missing, expected an array of arrays");
  const auto* array = node->as_array();
  if (!array || array->empty()) fail(key, "expected a non-empty array of arrays of numbers");
  std::vector<std::vector<double>> result;
  for (const toml::node& row_node : *array) {
    const auto* row = row_node.as_array();
    if (!row) fail(key, "expected an array of arrays of numbers");
    std::vector<double> values;
    for (const toml::node& element : *row) {
      if (!element.is_number()) fail(key, "expected an array of arrays of numbers");
      values.push_back(as_number(element, key));
    }
    const std::size_t wanted = columns          ? columns
                               : result.empty() ? values.size()
                                                : result.front().size();
    if (values.size() != wanted || wanted == 0)
      fail(key, "expected every row to have " + std::to_string(wanted ? wanted : 1) +
                    (wanted == 1 ? " number" : " numbers"));
    result.push_back(std::move(values));
  }
  return result;
}

const toml::array* TomlReader::array(const std::string& key) {
  const toml::node* node = find(key);
  if (!node) return nullptr;
  const auto* result = node->as_array();
  if (!result) fail(key, "expected an array");
  return result;
}

const toml::table* TomlReader::table(const std::string& key) {
  const toml::node* node = find(key);
  if (!node) return nullptr;
  const auto* sub = node->as_table();
  if (!sub) fail(key, "expected a table");
  return sub;
}

void TomlReader::reject_unknown_keys() const {
  for (const auto& [key, node] : table_) {
    const std::string name(key.str());
    if (std::find(used_.begin(), used_.end(), name) == used_.end())
      throw InputError(where_ + " " + name + ": unknown key");
  }
}

toml::table parse_toml(const std::string& text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    throw InputError(name + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column) +
                     ": malformed TOML: " + std::string(error.description()));
  }
}

}  // namespace hinfmc::study
