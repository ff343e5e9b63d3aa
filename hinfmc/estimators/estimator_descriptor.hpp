#pragma once
// What one estimator is to a campaign, declared once per estimator in its own file
// (hinfmc/estimators/ekf.cpp, ukf.cpp, hinf_observer.cpp, direct.cpp) and listed in
// registry.cpp. The configuration reader, the design step, calibration and the trial loop
// iterate the descriptors; none of them names an estimator's settings.
//
// An estimator has three parts:
//   EstimatorDescriptor  its vocabulary id, its configuration table and its defaults;
//   EstimatorSettings    what the campaign file says ([ekf] noise = "tuned"): read,
//                        validated, written to the stored configuration, and resolved for
//                        one scenario into a plan;
//   EstimatorPlan        the resolved options for one case (Q_d and R of the scenario's
//                        noise, a tuned q_d once calibration chose it), from which the batch
//                        kernel and the reference class are built — the same options for
//                        both, so tests/estimators/ compares them for every registered
//                        estimator.
// Its name, labels and colour are its row of vocabulary/estimator_table.hpp (the store and
// the reports read that table, below this layer).
//
// Thread safety: settings and plans are plain values; make_* build new objects.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinfmc/base/name_table.hpp"
#include "hinfmc/estimators/calibration_settings.hpp"
#include "hinfmc/sim/batch.hpp"
#include "hinfmc/sim/estimators.hpp"
#include "hinfmc/sim/nlpv_model.hpp"
#include "hinfmc/vocabulary/estimator_table.hpp"

namespace hinfmc::study {

class TomlReader;

/// Where a plant adds ω (sim/plants.hpp): to every row of ẋ (nlpv), or as joint
/// accelerations only (multibody, and a torque-input nlpv plant: a rigid arm's kinematic
/// rows take no force).
enum class ProcessNoiseEntry { EveryState, Accelerations };

/// What settings are resolved against: the scenario's step and noise, how ω enters, and
/// the prediction that matches the plant's step.
struct ScenarioNoise {
  double dt = 0.01;              ///< s
  double process_noise = 0;      ///< σ_ω
  double measurement_noise = 0;  ///< σ_v
  ProcessNoiseEntry entry = ProcessNoiseEntry::EveryState;
  /// rk4 for the RK4 nlpv plant and for the multibody arm (whose variable-step integrator
  /// has no discrete map to copy: rk4 is the closest discretization of the nominal model),
  /// euler for the Euler nlpv plant.
  sim::Prediction plant_prediction = sim::Prediction::Rk4;
  int steps = 1000;  ///< N = T/Δt, the samples after the first
};

/// How a model-based estimator predicts ([ekf], [ukf], [hinf] prediction; sim/prediction.hpp):
/// as the plant steps (ScenarioNoise::plant_prediction), or one named form.
enum class PredictionChoice { Plant, Euler, Rk4, Exact };

inline constexpr NameTable<PredictionChoice, 4> kPredictionNames{
    {{{PredictionChoice::Plant, "plant"},
      {PredictionChoice::Euler, "euler"},
      {PredictionChoice::Rk4, "rk4"},
      {PredictionChoice::Exact, "exact"}}}};

inline sim::Prediction resolve_prediction(PredictionChoice choice, const ScenarioNoise& noise) {
  switch (choice) {
    case PredictionChoice::Euler:
      return sim::Prediction::Euler;
    case PredictionChoice::Rk4:
      return sim::Prediction::Rk4;
    case PredictionChoice::Exact:
      return sim::Prediction::Exact;
    case PredictionChoice::Plant:
      break;
  }
  return noise.plant_prediction;
}

/// What a plan is built into: the case's nominal model and output, and the design's gains.
struct EstimatorCase {
  sim::NlpvModel model;  ///< the nominal model every model-based estimator predicts with
  sim::OutputMatrix C;
  double dt = 0.01;
  sim::GainMatrix L1, L2;  ///< the certified observer gains of the case's design
  /// The nominal model with the arm's payload set to a hypothesis (kg), for estimators that
  /// carry several models (the IMM); empty: `model` for every payload.
  std::function<sim::NlpvModel(double)> model_at_payload;
  /// The payload range the tuning conditions declare, kg (what a designer was told).
  double payload_lo = 0, payload_hi = 0;
};

class EstimatorPlan;

/// One point of a calibration grid: its settings in words (for the record), its plan.
struct TuningCandidate {
  nlohmann::json settings;
  std::unique_ptr<EstimatorPlan> plan;
};

class EstimatorPlan {
 public:
  virtual ~EstimatorPlan() = default;
  virtual std::unique_ptr<EstimatorPlan> clone() const = 0;
  virtual std::unique_ptr<sim::BatchEstimator> make_batch(const EstimatorCase& c) const = 0;
  virtual std::unique_ptr<sim::Estimator> make_reference(const EstimatorCase& c) const = 0;
  /// The candidates calibration tries (settings' tuning() = Tuning::Candidates), each a copy
  /// of this plan with one grid point, in grid order.
  virtual std::vector<TuningCandidate> candidates(const CalibrationSettings& /*settings*/) const {
    return {};
  }
  /// The numeric axes of that grid, which calibration extends past an edge (TuningAxis).
  virtual std::vector<TuningAxis> tuning_axes(const CalibrationSettings& /*settings*/) const {
    return {};
  }
  /// The candidate at `point`: a candidate's settings with an axis moved off the grid.
  virtual std::unique_ptr<EstimatorPlan> candidate_at(const nlohmann::json& /*point*/) const {
    return nullptr;
  }
};

/// What calibration chooses for an estimator.
enum class Tuning {
  None,        ///< nothing: the settings are the plan
  Candidates,  ///< one of its plan's candidates()
  Design,      ///< one of several certified designs (the H∞ observer; model/calibration.cpp)
};

class EstimatorSettings {
 public:
  virtual ~EstimatorSettings() = default;
  virtual std::unique_ptr<EstimatorSettings> clone() const = 0;
  /// Reads the estimator's table, refuses unknown keys and validates (InputError naming the
  /// file, table and key).
  virtual void read(TomlReader& reader) = 0;
  /// The table as the stored configuration holds it (every key, canonical values).
  virtual nlohmann::json to_json() const = 0;
  /// InvalidSetting naming the key when a value is impossible.
  virtual void validate() const = 0;
  virtual Tuning tuning() const { return Tuning::None; }
  /// Whether it inverts the scenario's R = σ_v² I (then σ_v must be > 0).
  virtual bool inverts_measurement_noise() const { return false; }
  /// The plan for one scenario; a tuned value is NaN until calibration replaces the plan
  /// (an estimator refuses a NaN q_d, so a forgotten calibration cannot run silently).
  virtual std::unique_ptr<EstimatorPlan> resolve(const ScenarioNoise& noise) const = 0;
};

struct EstimatorDescriptor {
  vocabulary::EstimatorId id;
  /// Its configuration table ("ekf"), or nullptr when it has nothing to configure.
  const char* table;
  std::unique_ptr<EstimatorSettings> (*defaults)();
};

/// One T (EstimatorSettings or EstimatorPlan) per estimator, with value semantics: a copy
/// copies each through clone(). get<S>() is the one of S::kId, as S.
template <typename T>
class PerEstimator {
 public:
  PerEstimator() = default;
  PerEstimator(const PerEstimator& other) { *this = other; }
  PerEstimator(PerEstimator&&) noexcept = default;
  PerEstimator& operator=(PerEstimator&&) noexcept = default;
  PerEstimator& operator=(const PerEstimator& other) {
    if (this != &other)
      for (std::size_t i = 0; i < slots_.size(); ++i)
        slots_[i] = other.slots_[i] ? other.slots_[i]->clone() : nullptr;
    return *this;
  }

  bool has(vocabulary::EstimatorId id) const { return slots_[vocabulary::index_of(id)] != nullptr; }
  T& at(vocabulary::EstimatorId id) { return checked(id); }
  const T& at(vocabulary::EstimatorId id) const { return checked(id); }
  void set(vocabulary::EstimatorId id, std::unique_ptr<T> value) {
    slots_[vocabulary::index_of(id)] = std::move(value);
  }
  template <typename S>
  S& get() {
    return dynamic_cast<S&>(at(S::kId));
  }
  template <typename S>
  const S& get() const {
    return dynamic_cast<const S&>(at(S::kId));
  }

 private:
  T& checked(vocabulary::EstimatorId id) const {
    const auto& slot = slots_[vocabulary::index_of(id)];
    if (!slot)
      throw std::logic_error(std::string("no settings or plan for estimator ") +
                             vocabulary::info(id).name);
    return *slot;
  }
  std::array<std::unique_ptr<T>, vocabulary::kEstimatorCount> slots_;
};

using EstimatorSettingsSet = PerEstimator<EstimatorSettings>;
using EstimatorPlanSet = PerEstimator<EstimatorPlan>;

}  // namespace hinfmc::study
