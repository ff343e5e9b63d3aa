#pragma once
// The names of the directories hinfmc's outputs are made of, where both the writers (the
// reproduction study) and the path rules of base/output.hpp need them.
//
// Thread safety: constants.

namespace hinfmc::study {

/// The sub-directories of a reproduction's out_dir that hold its two campaigns.
inline constexpr const char* kFaithfulDir = "paper-faithful";
inline constexpr const char* kRigorousDir = "rigorous";

}  // namespace hinfmc::study
