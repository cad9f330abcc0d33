// A checkpoint folder's MANIFEST.json (reach-agent train --resume, eval --checkpoint): the
// manifest is the input; the files it may name are left from the corpus' own writes. Each
// input is read twice: as it is, and, when it is a JSON object, signed with a valid checksum
// of its own, so that the fuzzer reaches the range checks behind the checksum and the uses of
// the values (the stage indexes the config's stages).
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "fuzz_target.h"
#include "reach/agent/checkpoint.h"
#include "reach/agent/experiment_config.h"
#include "reach/agent/trainer.h"
#include "reach/common/checksum.h"

namespace {

const char* kTwoStages = R"(
name: fuzz
algorithm: sac
stages:
  - {action_space: A1, episodes: 100}
  - {action_space: A2, episodes: 100}
)";

void writeManifest(const std::filesystem::path& dir, std::string_view bytes) {
  std::ofstream(dir / "MANIFEST.json", std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// What eval --checkpoint and train --resume do with a manifest they accept.
void useLatest(const std::filesystem::path& dir) {
  static const reach::agent::ExperimentConfig config =
      reach::agent::parseExperimentConfig(kTwoStages);
  try {
    const auto files = reach::agent::CheckpointDir(dir.string()).latest();
    reach::agent::CheckpointDir(dir.string()).peek();
    if (!files) return;
    reach::agent::checkStageInConfig(*files, static_cast<int>(config.stages.size()));
    (void)reach::agent::agentSpaceForStage(config, files->stage);
  } catch (const std::runtime_error&) {
  }
}

}  // namespace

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
  const std::string_view input = reach::fuzz::bytesOf(data, size);
  writeManifest(dir, input);
  useLatest(dir);
  nlohmann::json m = nlohmann::json::parse(input, nullptr, false);
  if (m.is_discarded() || !m.is_object()) return 0;
  m.erase("manifest_fnv1a64");
  m["manifest_fnv1a64"] = reach::checksumHex(reach::fnv1a64(m.dump()));
  writeManifest(dir, m.dump());
  useLatest(dir);
  return 0;
}
