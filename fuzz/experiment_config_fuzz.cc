// The experiment config parser (reach-agent train --config, --set; reach-web's new runs) on
// arbitrary input: the YAML text up to the first NUL byte, then --set overrides separated by
// NUL bytes.
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "reach/agent/experiment_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input = reach::fuzz::bytesOf(data, size);
  const auto nul = input.find('\0');
  const std::string yaml(input.substr(0, nul));
  std::vector<std::string> sets;
  for (auto rest = nul == std::string_view::npos ? std::string_view() : input.substr(nul + 1);
       !rest.empty();) {
    const auto end = rest.find('\0');
    sets.emplace_back(rest.substr(0, end));
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
  }
  try {
    reach::agent::parseExperimentConfig(yaml, sets);
  } catch (const std::exception&) {
    // A clear refusal is the expected outcome for most inputs.
  }
  return 0;
}
