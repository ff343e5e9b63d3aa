#pragma once
// The number formats every machine-readable output shares, so two runs compare byte for byte.
#include <nlohmann/json.hpp>
#include <string>

namespace hinfmc::vocabulary {

/// 17 significant digits, which round-trip every double ("nan" for NaN): every CSV this
/// project writes.
std::string full_precision(double value);

/// A number for JSON: the value when finite, null otherwise (JSON has no NaN or infinity).
nlohmann::ordered_json json_number(double value);

}  // namespace hinfmc::vocabulary
