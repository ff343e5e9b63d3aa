#include "hinfmc/config/plant_settings.hpp"

#include "hinfmc/base/errors.hpp"

namespace hinfmc::study {

void UncertaintyModel::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& expected) {
    throw InvalidSetting(field, setting_text(value), expected);
  };
  if (!(payload_min >= 0)) fail("payload_min", payload_min, "a mass >= 0 kg");
  if (!(payload_max >= payload_min)) fail("payload_max", payload_max, "payload_max >= payload_min");
  if (!(payload_mean >= 0)) fail("payload_mean", payload_mean, "a mass >= 0 kg");
  if (!(payload_std > 0)) fail("payload_std", payload_std, "a standard deviation > 0 kg");
  if (payload == Payload::TruncatedNormal && (payload_mean < payload_min - 3 * payload_std ||
                                              payload_mean > payload_max + 3 * payload_std))
    fail("payload_mean", payload_mean,
         "the truncated normal to have mass in [payload_min, payload_max]");
  if (!(delta_a_bound >= 0)) fail("delta_a_bound", delta_a_bound, "a norm bound >= 0");
  if (!(delta_a_frequency > 0))
    fail("delta_a_frequency", delta_a_frequency, "a frequency > 0 rad/s");
  if (!(link_mass_percent >= 0 && link_mass_percent < 100))
    fail("link_mass_percent", link_mass_percent, "0 <= percent < 100");
  if (!(link_length_percent >= 0 && link_length_percent < 100))
    fail("link_length_percent", link_length_percent, "0 <= percent < 100");
}

PlantKind parse_plant(const std::string& text) {
  return kPlantNames.parse(text, "plant");
}

std::string to_string(PlantKind plant) {
  return kPlantNames.name(plant);
}

}  // namespace hinfmc::study
