#pragma once
// Every estimator's descriptor, in the order of vocabulary/estimator_table.hpp. Adding an
// estimator: its row in that table, its own file here (settings, plan, descriptor; see
// ekf.cpp), its kernels in sim/, and one line in registry.cpp.
//
// Thread safety: immutable after first use; every function is pure.
#include <array>

#include "hinfmc/estimators/estimator_descriptor.hpp"

namespace hinfmc::study {

/// The descriptors, indexed by vocabulary::index_of(id).
const std::array<EstimatorDescriptor, vocabulary::kEstimatorCount>& estimator_descriptors();
const EstimatorDescriptor& descriptor(vocabulary::EstimatorId id);

/// Every estimator's default settings.
EstimatorSettingsSet default_estimator_settings();

/// Every estimator's plan for one scenario.
EstimatorPlanSet resolve_plans(const EstimatorSettingsSet& settings, const ScenarioNoise& noise);

}  // namespace hinfmc::study
