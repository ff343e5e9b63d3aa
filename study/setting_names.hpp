#pragma once
// One name table per enum of the settings: the configuration reader parses with it, to_json
// and every to_string() write with it, and help texts and messages list its choices, so a
// spelling exists once. (The estimators' table is vocabulary/estimators.hpp; Simbody's
// integrators are named by sim::parse_integrator / sim::to_string.)
//
// Thread safety: immutable tables, pure functions.
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/estimators.hpp"
#include "sim/plants.hpp"
#include "study/errors.hpp"
#include "study/estimator_settings.hpp"
#include "study/scenario.hpp"
#include "study/trial.hpp"
#include "synthesis/formulations.hpp"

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

inline constexpr NameTable<PlantKind, 2> kPlantNames{
    {{{PlantKind::Nlpv, "nlpv"}, {PlantKind::Multibody, "multibody"}}}};
inline constexpr NameTable<Measurement, 2> kMeasurementNames{
    {{{Measurement::Full, "full"}, {Measurement::Angles, "angles"}}}};
inline constexpr NameTable<sim::InputModel, 2> kInputModelNames{
    {{{sim::InputModel::Paper, "paper"}, {sim::InputModel::Torque, "torque"}}}};
inline constexpr NameTable<ScheduleKind, 3> kScheduleNames{
    {{{ScheduleKind::Sine, "sine"},
      {ScheduleKind::Constant, "constant"},
      {ScheduleKind::Measured, "measured"}}}};
inline constexpr NameTable<UncertaintyModel::Payload, 3> kPayloadNames{
    {{{UncertaintyModel::Payload::Uniform, "uniform"},
      {UncertaintyModel::Payload::TruncatedNormal, "normal-truncated"},
      {UncertaintyModel::Payload::Fixed, "fixed"}}}};
/// [uncertainty] delta_a: whether ΔA(t) varies in time.
inline constexpr NameTable<bool, 2> kDeltaAKindNames{
    {{{false, "constant"}, {true, "time-varying"}}}};
inline constexpr NameTable<synthesis::Formulation, 2> kFormulationNames{
    {{{synthesis::Formulation::BoundedReal, "bounded-real"},
      {synthesis::Formulation::Paper, "paper"}}}};
inline constexpr NameTable<EkfVariant, 2> kEkfVariantNames{
    {{{EkfVariant::Discrete, "discrete"}, {EkfVariant::Paper, "paper"}}}};
inline constexpr NameTable<NoiseModel, 3> kNoiseModelNames{{{{NoiseModel::Matched, "matched"},
                                                             {NoiseModel::Paper, "paper"},
                                                             {NoiseModel::Tuned, "tuned"}}}};
inline constexpr NameTable<HinfTuning, 2> kHinfTuningNames{
    {{{HinfTuning::Fixed, "fixed"}, {HinfTuning::Calibrated, "calibrated"}}}};
inline constexpr NameTable<sim::PlantIntegrator, 2> kPlantIntegratorNames{
    {{{sim::PlantIntegrator::RungeKutta4, "rk4"}, {sim::PlantIntegrator::Euler, "euler"}}}};

}  // namespace hinfmc::study
