#pragma once
// The two failures the CLI maps to documented exit codes. Everything the user typed or
// supplied (options, files, values in them) that is wrong is an InputError (exit 2);
// a well-posed synthesis problem that has no certified solution is Infeasible (exit 3).
#include <stdexcept>
#include <string>

namespace hinfmc::study {

/// Bad usage or bad input. The message names the input and what was expected, on one line.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The LMI problem was solved honestly and has no certified solution (infeasible,
/// unbounded without normalization, or the solver failed); the message gives the reason.
struct SynthesisFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// `hinfmc regress` found values outside tolerance (exit 1); the report is already printed.
struct RegressionDrift : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The results database could not be written mid-run (disk full, read-only file system);
/// the blocks committed before are intact (exit 1).
struct StorageFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A campaign stopped by SIGINT/SIGTERM after committing its finished blocks (exit 130).
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

}  // namespace hinfmc::study
