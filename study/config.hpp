#pragma once
// The hinfmc configuration file (TOML). One format for every subcommand; each reads the
// tables it needs. Documented in README.md ("Configuration file") and examples/arm.toml.
//
//   [arm]       physical parameters of the arm (sim::ArmParameters; SI units)
//   [polytope]  operating_points = [[θ1, θ2], ...]  (rad) — the vertex configurations at
//               which the arm is linearized at rest; at least two.
//
// Every value is validated; a message names the file, table and key, and what was
// expected. Unknown tables and keys are errors.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/arm.hpp"

namespace hinfmc::study {

struct Config {
  sim::ArmParameters arm;
  /// Vertex configurations (rad). Default: hanging (0, 0) and raised (π/4, π/4).
  std::vector<Eigen::Vector2d> operating_points;
  /// Where the configuration came from ("built-in default" or the file path).
  std::string source;
  /// The file's text as read (empty for the built-in default), for provenance.
  std::string text;
};

/// The built-in default: the nominal arm of sim::ArmParameters and its two vertex points.
Config default_config();

/// Reads and validates a configuration file. Throws InputError.
Config load_config(const std::string& path);

/// Same, from TOML text; `name` labels messages (a file name).
Config parse_config(const std::string& text, const std::string& name);

}  // namespace hinfmc::study
