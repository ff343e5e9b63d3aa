#include "hinfmc/sim/deterministic_math.hpp"

#include <sleef.h>

namespace hinfmc::sim {

double deterministic_log(double x) {
  return Sleef_cinz_logd1_u10purec(x);
}

double deterministic_exp(double x) {
  return Sleef_cinz_expd1_u10purec(x);
}

}  // namespace hinfmc::sim
