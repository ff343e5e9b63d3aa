#pragma once
// Elementary functions whose results are the same bits on every machine: SLEEF's scalar cinz
// functions (the ones sim/batch.hpp's Box–Muller and lane kernels use), for the random streams
// and the filters whose numbers must replay across machines.
//
// Thread safety: pure functions.

namespace hinfmc::sim {

double deterministic_log(double x);  ///< natural log
double deterministic_exp(double x);

}  // namespace hinfmc::sim
