// Agent files (reach-agent checkpoints' agent-G.bin): the checksummed archive, then the agent's
// sections. The fuzzer mostly exercises the checksum refusal; inputs in the corpus carry a valid
// checksum so the sections behind it are reached too.
#include <cstdlib>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "fuzz_target.h"
#include "reach/rl/td3.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto agent = [] {
    reach::rl::OffPolicyConfig c;
    c.obs_dim = 6;
    c.goal_dim = 2;
    c.action_dim = 2;
    c.hidden = {16, 16};
    c.buffer_size = 64;
    c.her.goal_offset_in_obs = 2;
    return std::make_unique<reach::rl::Td3>(c);
  }();
  // REACH_FUZZ_SEED_OUT=FILE: write this agent there (the corpus' valid file) and stop.
  if (const char* out = std::getenv("REACH_FUZZ_SEED_OUT")) {
    agent->save(out);
    std::exit(0);
  }
  const auto path = reach::fuzz::scratchDir() / "agent.bin";
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    agent->load(path.string());
  } catch (const std::runtime_error&) {
  }
  return 0;
}
