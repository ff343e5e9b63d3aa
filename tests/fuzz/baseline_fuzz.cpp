// libFuzzer target for the regress baseline reader: any byte string given as a baseline must
// either be refused with InputError (exit 2) or compare with a real campaign's baseline
// (exit 0 or 1) — never crash, hang, leak or trip a sanitizer.
//   build/run: scripts/fuzz (README.md, "Fuzzing").
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/study/regression.hpp"

namespace {

/// The `now` side: a baseline written by build_baseline (tests/baselines/multibody.baseline.json).
const hinfmc::vocabulary::OrderedJson& reference() {
  static const hinfmc::vocabulary::OrderedJson now = [] {
    std::ifstream in(HINFMC_REFERENCE_BASELINE);
    std::ostringstream text;
    text << in.rdbuf();
    return hinfmc::study::parse_baseline(text.str(), HINFMC_REFERENCE_BASELINE);
  }();
  return now;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const hinfmc::vocabulary::OrderedJson then = hinfmc::study::parse_baseline(text, "fuzz.json");
    (void)hinfmc::study::compare_with_baseline(reference(), then, {}, "fuzz.json");
  } catch (const hinfmc::study::InputError&) {
  }
  return 0;
}
