#pragma once
// The plant a case simulates and the per-trial randomness of its model (DESIGN.md §4): the
// settings of [campaign] plants and [uncertainty], read by config/ and used by model/.
//
// Thread safety: plain values; validate() is pure.
#include <string>

#include "hinfmc/base/name_table.hpp"

namespace hinfmc::study {

enum class PlantKind { Nlpv, Multibody };
PlantKind parse_plant(const std::string& text);  // "nlpv" | "multibody"
std::string to_string(PlantKind plant);

/// Per-trial randomness of the plant (DESIGN.md §4). Estimators always use the nominal model.
struct UncertaintyModel {
  enum class Payload { Uniform, TruncatedNormal, Fixed };
  Payload payload = Payload::Uniform;
  double payload_min = 0.0;   ///< kg (Uniform, TruncatedNormal bounds)
  double payload_max = 1.0;   ///< kg
  double payload_mean = 0.5;  ///< kg (TruncatedNormal; Fixed uses it as the value)
  double payload_std = 0.2;   ///< kg (TruncatedNormal)
  /// ΔA₀ = s·L_φ·G/‖G‖₂ with G a 4×4 standard normal matrix and s ~ U(0, 1), so
  /// ‖ΔA(t)‖₂ ≤ L_φ; 0 disables the extra ΔA term.
  double delta_a_bound = 0.09;
  bool delta_a_time_varying = false;  ///< ΔA(t) = ΔA₀ cos(Ω t + φ), φ ~ U(0, 2π)
  double delta_a_frequency = 1.0;     ///< Ω, rad/s
  double link_mass_percent = 0.0;     ///< each link mass scaled by 1 + p/100·U(−1, 1)
  double link_length_percent = 0.0;   ///< each length (and com) scaled likewise
  /// InvalidSetting naming the field (e.g. "payload_max") when a value is impossible.
  void validate() const;
};

inline constexpr NameTable<PlantKind, 2> kPlantNames{
    {{{PlantKind::Nlpv, "nlpv"}, {PlantKind::Multibody, "multibody"}}}};
inline constexpr NameTable<UncertaintyModel::Payload, 3> kPayloadNames{
    {{{UncertaintyModel::Payload::Uniform, "uniform"},
      {UncertaintyModel::Payload::TruncatedNormal, "normal-truncated"},
      {UncertaintyModel::Payload::Fixed, "fixed"}}}};
/// [uncertainty] delta_a: whether ΔA(t) varies in time.
inline constexpr NameTable<bool, 2> kDeltaAKindNames{
    {{{false, "constant"}, {true, "time-varying"}}}};

}  // namespace hinfmc::study
