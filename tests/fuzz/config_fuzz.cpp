// libFuzzer target for the configuration parser: any byte string must either parse into a
// validated Config or raise InputError — never crash, hang, leak or trip a sanitizer.
//   build/run: see README.md ("Fuzzing the configuration parser").
#include <cstddef>
#include <cstdint>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const hinfmc::study::Config config = hinfmc::study::parse_config(text, "fuzz.toml");
    // A configuration that parses must also serialize (the path --resume compares).
    (void)hinfmc::study::to_json(config).dump();
  } catch (const hinfmc::study::InputError&) {
  }
  return 0;
}
