#include "hinfmc/config/metric_settings.hpp"

#include <cmath>

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

void MetricSettings::validate() const {
  if (steady_from && !(*steady_from >= 0 && std::isfinite(*steady_from)))
    throw InvalidSetting("steady_from", setting_text(*steady_from), "a time >= 0 s");
  if (!(convergence_band >= 1 && std::isfinite(convergence_band)))
    throw InvalidSetting("convergence_band", setting_text(convergence_band),
                         "a multiple >= 1 of the state's scale");
  if (!(convergence_floor >= 0 && std::isfinite(convergence_floor)))
    throw InvalidSetting("convergence_floor", setting_text(convergence_floor),
                         "a finite error >= 0");
  require_setting(rate_scale > 0 && std::isfinite(rate_scale), "rate_scale", rate_scale,
                  "a rate error scale > 0 (rad/s)");
  require_setting(convergence_dwell >= 0 && convergence_dwell <= 1e3, "convergence_dwell",
                  convergence_dwell, "a time within [0, 1000] s");
  require_setting(margin > 0 && margin <= 0.5, "margin", margin,
                  "a relative margin within (0, 0.5] (0.05: ratios within 5 % are no difference)");
}

}  // namespace hinfmc::study
