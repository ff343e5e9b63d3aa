#pragma once
// The name tables of the settings' enums, in one include for the configuration reader and the
// command line: each table sits beside its enum (config/plant_settings.hpp, scenario.hpp,
// the estimators' files of estimators/); this header adds the tables of the enums of sim/ and
// synthesis/. The reader parses with a table, to_json and every to_string() write with it, and help
// texts and messages list its choices, so a spelling exists once. (The estimators' table is
// vocabulary/estimator_table.hpp; Simbody's integrators are named by sim::parse_integrator.)
//
// Thread safety: immutable tables, pure functions.
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinfmc/base/name_table.hpp"
#include "hinfmc/config/plant_settings.hpp"
#include "hinfmc/config/scenario.hpp"
#include "hinfmc/estimators/ekf.hpp"
#include "hinfmc/estimators/hinf_observer.hpp"
#include "hinfmc/estimators/kalman_noise.hpp"
#include "hinfmc/sim/estimators.hpp"
#include "hinfmc/sim/plants.hpp"
#include "hinfmc/synthesis/formulations.hpp"

namespace hinfmc::study {

inline constexpr NameTable<sim::InputModel, 2> kInputModelNames{
    {{{sim::InputModel::Paper, "paper"}, {sim::InputModel::Torque, "torque"}}}};
inline constexpr NameTable<synthesis::Formulation, 2> kFormulationNames{
    {{{synthesis::Formulation::BoundedReal, "bounded-real"},
      {synthesis::Formulation::Paper, "paper"}}}};
inline constexpr NameTable<sim::PlantIntegrator, 2> kPlantIntegratorNames{
    {{{sim::PlantIntegrator::RungeKutta4, "rk4"}, {sim::PlantIntegrator::Euler, "euler"}}}};

}  // namespace hinfmc::study
