// The experiment config parser (reach-agent train --config) on arbitrary YAML.
#include <stdexcept>
#include <string>

#include "fuzz_target.h"
#include "reach/agent/experiment_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    reach::agent::parseExperimentConfig(std::string(reach::fuzz::bytesOf(data, size)));
  } catch (const std::exception&) {
    // A clear refusal is the expected outcome for most inputs.
  }
  return 0;
}
