// Robot descriptions: URDF XML through urdfdom into a serial chain (reach-server --urdf).
#include <stdexcept>
#include <string>

#include "fuzz_target.h"
#include "reach/sim/robot_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    reach::sim::parseRobotModel(std::string(reach::fuzz::bytesOf(data, size)));
  } catch (const std::exception&) {
  }
  return 0;
}
