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

UncertaintyModel tuning_uncertainty(const TuningConditions& tuning, const UncertaintyModel& test,
                                    double nominal_payload) {
  switch (tuning.kind) {
    case TuningConditions::Kind::Test:
      return test;
    case TuningConditions::Kind::Declared:
      return tuning.declared;
    case TuningConditions::Kind::Nominal:
      break;
  }
  UncertaintyModel nominal = test;
  nominal.payload = UncertaintyModel::Payload::Fixed;
  nominal.payload_mean = nominal_payload;
  nominal.delta_a_bound = 0;
  nominal.link_mass_percent = 0;
  nominal.link_length_percent = 0;
  return nominal;
}

NoiseSettings tuning_noise(const TuningConditions& tuning, const NoiseSettings& test) {
  const bool gaussian = tuning.kind == TuningConditions::Kind::Nominal ||
                        (tuning.kind == TuningConditions::Kind::Declared && tuning.gaussian_noise);
  if (!gaussian) return test;
  NoiseSettings noise = test;
  noise.process = noise.measurement = NoiseClass::Gaussian;
  return noise;
}

double NoiseSettings::variance(NoiseClass kind) const {
  switch (kind) {
    case NoiseClass::Gaussian:
    case NoiseClass::StudentT:
      return 1;
    case NoiseClass::Outliers:
      return 1 - outlier_rate + outlier_rate * outlier_scale * outlier_scale;
    case NoiseClass::Bounded:
      return bound * bound / 3;
  }
  return 1;
}

void NoiseSettings::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& expected) {
    throw InvalidSetting(field, setting_text(value), expected);
  };
  // ν <= 2 has no variance to match; beyond 1e6 it is the normal to every digit reported.
  if (!(nu > 2 && nu <= 1e6)) fail("nu", nu, "degrees of freedom 2 < nu <= 1e6");
  if (!(outlier_rate >= 0 && outlier_rate <= 1))
    fail("outlier_rate", outlier_rate, "a probability 0 <= outlier_rate <= 1");
  if (!(outlier_scale >= 1 && outlier_scale <= 1e6))
    fail("outlier_scale", outlier_scale, "a scale 1 <= outlier_scale <= 1e6");
  if (!(bound > 0 && bound <= 1e6))
    fail("bound", bound, "a bound 0 < bound <= 1e6 (in units of σ)");
}

PlantKind parse_plant(const std::string& text) {
  return kPlantNames.parse(text, "plant");
}

std::string to_string(PlantKind plant) {
  return kPlantNames.name(plant);
}

}  // namespace hinfmc::study
