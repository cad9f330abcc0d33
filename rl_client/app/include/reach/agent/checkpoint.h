#pragma once
// A run's checkpoint directory (OUT/checkpoint/). Each checkpoint is a generation of files
// (agent-G.bin, state-G.bin, config-G.yaml), each written atomically, and MANIFEST.json
// written last names the current generation: a checkpoint cut short by a crash is never
// picked up because the manifest still names the previous, complete one.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace reach::agent {

struct CheckpointFiles {
  int generation = 0;
  std::int64_t episodes = 0;
  int stage = 0;                     // the stage the agent was training in
  std::string agent, state, config;  // full paths
};

class CheckpointDir {
 public:
  explicit CheckpointDir(std::string dir);
  const std::string& dir() const { return dir_; }
  // save_agent writes the agent file at the path it is given.
  CheckpointFiles write(std::int64_t episodes, int stage,
                        const std::function<void(const std::string&)>& save_agent,
                        const std::string& state_bytes, const std::string& config_yaml);
  // The complete checkpoint the manifest names (sizes and checksums checked); nullopt when
  // there is none. Throws std::runtime_error naming the file that is damaged or foreign.
  std::optional<CheckpointFiles> latest() const;

  // DIR itself or DIR/checkpoint, whichever holds a manifest.
  static std::optional<std::string> locate(const std::string& dir);

 private:
  std::string dir_;
};

}  // namespace reach::agent
