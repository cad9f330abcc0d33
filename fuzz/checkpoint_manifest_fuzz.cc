// A checkpoint folder's MANIFEST.json (reach-agent train --resume, eval --checkpoint): the
// manifest is the input; the files it may name are left from the corpus' own writes.
#include <fstream>
#include <stdexcept>

#include "fuzz_target.h"
#include "reach/agent/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto dir = reach::fuzz::scratchDir() / "checkpoint";
  static const bool made = [&] {
    std::filesystem::create_directories(dir);
    for (const char* name : {"agent-000001.bin", "state-000001.bin", "config-000001.yaml"}) {
      std::ofstream(dir / name) << "x";
    }
    return true;
  }();
  (void)made;
  std::ofstream(dir / "MANIFEST.json", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    reach::agent::CheckpointDir(dir.string()).latest();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
