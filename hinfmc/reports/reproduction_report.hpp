#pragma once
// The reproduction of the paper's Tables 1 and 2 (`hinfmc reproduce`): every cell as
// paper value | our seeded run | our Monte Carlo mean with 95 % CI | paper value inside the
// CI?, for the paper-faithful settings and, beside them, the rigorous ones; then the
// paper's gaps and inconsistencies (DESIGN.md §6), each with what the suite did and the
// evidence. The paper's own numbers come from one data file, reports/data/paper_tables.json
// (compiled in), with their table and cell; every other number comes from the input.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hinfmc/vocabulary/reproduction_record.hpp"

namespace hinfmc::reports {

using OrderedJson = nlohmann::ordered_json;

/// The paper's published values (reports/data/paper_tables.json).
const OrderedJson& paper_values();

using vocabulary::ReproducedSettings;
using vocabulary::ReproductionInput;

/// Writes reproduction.md and reproduction.html into `dir`. Throws std::runtime_error when
/// a file cannot be written.
void write_reproduction(const ReproductionInput& input, const std::string& dir);

}  // namespace hinfmc::reports
