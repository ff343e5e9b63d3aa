#pragma once
// The MPI codec of a block of trial records: CBOR, which keeps every double bit for bit
// (float64, NaN included), so a block computed on another rank is stored exactly as if
// computed here.
#include <cstdint>
#include <vector>

#include "hinfmc/model/trial_record.hpp"

namespace hinfmc::study {

std::vector<std::uint8_t> encode_block(const std::vector<TrialRecord>& records);
/// The records encode_block() encoded; an exception (nlohmann::json) on bytes it did not
/// write.
std::vector<TrialRecord> decode_block(const std::vector<std::uint8_t>& bytes);

}  // namespace hinfmc::study
