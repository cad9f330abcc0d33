// Scene files (reach-server --scene): YAML with the table, the target's area and limits.
#include <fstream>
#include <stdexcept>

#include "fuzz_target.h"
#include "reach/sim/scene_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = reach::fuzz::scratchDir() / "scene.yaml";
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    reach::sim::loadSceneConfig(path.string());
  } catch (const std::exception&) {
  }
  return 0;
}
