#pragma once
// A run's checkpoint directory (OUT/checkpoint/). Each checkpoint is a generation of files
// (agent-G.bin, state-G.bin, config-G.yaml), each written atomically, and MANIFEST.json
// written last names the current generation: a checkpoint cut short by a crash is never
// picked up because the manifest still names the previous, complete one. The manifest carries
// a checksum of its own (version 3), so damage to it is blamed on it and not on the files it
// names, and every value in it is checked against its range before anything uses it.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace reach::agent {

struct CheckpointFiles {
  int generation = 0;
  std::int64_t episodes = 0;
  int stage = 0;                               // the stage the agent was training in
  std::string manifest, agent, state, config;  // full paths
};

class CheckpointDir {
 public:
  explicit CheckpointDir(std::string dir);
  const std::string& dir() const { return dir_; }
  // save_agent writes the agent file at the path it is given.
  CheckpointFiles write(std::int64_t episodes, int stage,
                        const std::function<void(const std::string&)>& save_agent,
                        const std::string& state_bytes, const std::string& config_yaml);
  // The complete checkpoint the manifest names (the manifest's own checksum, its values, the
  // files' sizes and checksums checked); nullopt when there is none. Throws
  // std::runtime_error naming the file that is damaged or foreign.
  std::optional<CheckpointFiles> latest() const;
  // As latest(), but the files are only sized, not read: cheap enough for a status view
  // polled many times a second (the manifest itself is fully checked).
  std::optional<CheckpointFiles> peek() const;

  // DIR itself or DIR/checkpoint, whichever holds a manifest.
  static std::optional<std::string> locate(const std::string& dir);

 private:
  std::optional<CheckpointFiles> read(bool checksum_files) const;
  std::string dir_;
};

// Throws std::runtime_error naming the manifest when its stage is not one of the `stages`
// stages of the config the checkpoint is used with.
void checkStageInConfig(const CheckpointFiles& files, int stages);

}  // namespace reach::agent
