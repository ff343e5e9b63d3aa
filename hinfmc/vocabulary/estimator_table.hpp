#pragma once
// The estimators a campaign can compare, declared once. Everything that names an estimator
// (the configuration's `[campaign] estimators`, the database's `estimator` column, the
// series columns, the export, the summary, the report's tables, legends and colours) reads
// this table. Its settings, plan and factories are its descriptor in estimators/ (listed
// in estimators/registry.cpp); docs/architecture.md ("Extending") says how to add one.
//
// Thread safety: the table is immutable; every function is pure.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace hinfmc::vocabulary {

enum class EstimatorId { Hinf, Ekf, Ukf, Direct, AdaptiveEkf, Imm };

struct EstimatorInfo {
  EstimatorId id;
  const char* name;   ///< stored, exported and configured spelling ("hinf")
  const char* label;  ///< for readers of tables and figures ("H∞")
  const char* latex;  ///< for tables.tex ("$H_\\infty$")
  /// For gnuplot's enhanced text in UTF-8 ("H_∞"; not the Symbol font's \245, whose byte is
  /// not UTF-8 and makes an SVG unreadable to browsers).
  const char* gnuplot;
  const char* colour;       ///< figure colour, "#rrggbb"
  const char* colour_name;  ///< the same colour in words, for captions ("red")
  const char* description;  ///< one line for help texts and reports
};

inline constexpr std::array<EstimatorInfo, 6> kEstimators{{
    {EstimatorId::Hinf, "hinf", "H∞", "$H_\\infty$", "H_∞", "#c0392b", "red",
     "polytopic H∞ observer with certified LMI gains (paper eq. 4, 30; settings in [hinf])"},
    {EstimatorId::Ekf, "ekf", "EKF", "EKF", "EKF", "#27ae60", "green",
     "extended Kalman filter: discrete (default) or the paper's §3.5 as printed ([ekf])"},
    {EstimatorId::Ukf, "ukf", "UKF", "UKF", "UKF", "#2471a3", "blue",
     "unscented Kalman filter, scaled sigma points of Wan & van der Merwe ([ukf])"},
    {EstimatorId::Direct, "direct", "direct", "direct", "direct", "#7f8c8d", "grey",
     "the trivial baseline: measured states read from y, rates by backward differences"},
    {EstimatorId::AdaptiveEkf, "aekf", "adaptive EKF", "AEKF", "AEKF", "#8e44ad", "purple",
     "EKF whose Q is estimated from a window of its innovations (Mohamed-Schwarz; [aekf])"},
    {EstimatorId::Imm, "imm", "IMM", "IMM", "IMM", "#d35400", "orange",
     "interacting multiple-model filter: an EKF per payload hypothesis, Markov switching ([imm])"},
}};
/// The baseline every other estimator is also compared with when a campaign runs it.
inline constexpr EstimatorId kBaselineEstimator = EstimatorId::Direct;
inline constexpr std::size_t kEstimatorCount = kEstimators.size();

const EstimatorInfo& info(EstimatorId id);
inline std::size_t index_of(EstimatorId id) {
  return static_cast<std::size_t>(id);
}

/// The estimator named `name`, or nothing.
std::optional<EstimatorId> find_estimator(const std::string& name);
/// "hinf, ekf": the accepted names, for messages and help texts.
std::string estimator_names();
/// Every estimator in table order.
std::vector<EstimatorId> all_estimators();
/// What a campaign runs when it names none: H∞, EKF, UKF and direct.
std::vector<EstimatorId> default_estimators();
/// The stored spellings of `estimators`, in their order.
std::vector<std::string> names_of(const std::vector<EstimatorId>& estimators);

}  // namespace hinfmc::vocabulary
