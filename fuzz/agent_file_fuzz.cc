// Agent files (reach-agent checkpoints' agent-G.bin): the checksummed archive, then the agent's
// sections. Each input is read twice: as it is (the checksum refuses nearly every mutation),
// and signed with a valid checksum of its own (its last 8 bytes replaced), so that the fuzzer
// reaches the range checks behind the checksum. An agent that loads then trains a few batches
// from its replay buffer: the loaded ring positions are used, not only read.
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "fuzz_target.h"
#include "reach/common/checksum.h"
#include "reach/rl/td3.h"

namespace {

using reach::rl::Td3;

std::unique_ptr<Td3> makeAgent() {
  reach::rl::OffPolicyConfig c;
  c.obs_dim = 6;
  c.goal_dim = 2;
  c.action_dim = 2;
  c.hidden = {16, 16};
  c.buffer_size = 64;
  c.batch_size = 8;
  c.her.goal_offset_in_obs = 2;
  return std::make_unique<Td3>(c);
}

// REACH_FUZZ_SEED_OUT=FILE: the corpus' valid files, FILE (no replay) and FILE.replay (three
// episodes in the ring, one across its end).
void writeSeeds(Td3& agent, const std::string& out) {
  agent.save(out);
  reach::rl::EpisodeBuffer ep({6, 2, 2, 0});
  reach::rl::VecR o = reach::rl::VecR::Zero(6), g = reach::rl::VecR::Zero(2), a = g;
  for (int t = 0; t < 30; ++t) ep.append(o, g, g, a, -1.0f, o, g, t == 29, false);
  for (int i = 0; i < 3; ++i) agent.storeEpisode(ep);
  agent.save(out + ".replay", /*include_replay=*/true);
}

void load(Td3& agent, const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  try {
    agent.load(path.string());
    agent.train(2);
  } catch (const std::runtime_error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::unique_ptr<Td3> agent = makeAgent();
  if (const char* out = std::getenv("REACH_FUZZ_SEED_OUT")) {
    writeSeeds(*agent, out);
    std::exit(0);
  }
  const auto path = reach::fuzz::scratchDir() / "agent.bin";
  const std::string_view input = reach::fuzz::bytesOf(data, size);
  load(*agent, path, input);
  if (size < sizeof(std::uint64_t)) return 0;
  std::string signed_input(input.substr(0, size - sizeof(std::uint64_t)));
  const std::uint64_t sum = reach::fnv1a64(signed_input);
  signed_input.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  load(*agent, path, signed_input);
  return 0;
}
