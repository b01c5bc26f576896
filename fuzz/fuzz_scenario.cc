// Fuzz target: the scenario loader (yaml-cpp and cfverify's key checks). The text is parsed as
// a scenario file in a scratch folder; bad input must end in cfverify::Error, never in a crash,
// a hang or another exception.
#include <cstdint>
#include <string>

#include "cfverify/common/error.h"
#include "cfverify/scenario/scenario.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)cfverify::scenario::ParseScenario(text, cfverify::fuzz::ScratchDir() / "scene.yaml");
  } catch (const cfverify::Error&) {
  }
  return 0;
}
