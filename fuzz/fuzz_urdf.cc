// Fuzz target: the URDF loader (urdfdom, the chain builder, collision shapes). Bad input must end
// in cfverify::Error, never in a crash, a hang or another exception.
#include <cstdint>
#include <string>

#include "cfverify/common/error.h"
#include "cfverify/robot/robot_model.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    (void)cfverify::robot::RobotModel::FromUrdfString(xml, cfverify::fuzz::ScratchDir(), {},
                                                      "fuzz.urdf");
  } catch (const cfverify::Error&) {
  }
  return 0;
}
