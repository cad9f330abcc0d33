#include "reach/agent/checkpoint.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "reach/common/atomic_file.h"

namespace fs = std::filesystem;

namespace reach::agent {
namespace {

constexpr const char* kManifest = "MANIFEST.json";
constexpr const char* kFormat = "reach-agent-checkpoint";

std::string generationName(const char* stem, int generation, const char* ext) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s-%06d.%s", stem, generation, ext);
  return buf;
}

// Files of generations other than `keep`, left from earlier checkpoints or a crash.
void removeOtherGenerations(const fs::path& dir, int keep) {
  const std::string suffix = generationName("", keep, "");
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const bool ours = name.rfind("agent-", 0) == 0 || name.rfind("state-", 0) == 0 ||
                      name.rfind("config-", 0) == 0;
    if (ours && name.find(suffix) == std::string::npos) {
      std::error_code ec;
      fs::remove(e.path(), ec);
    }
  }
}

}  // namespace

CheckpointDir::CheckpointDir(std::string dir) : dir_(std::move(dir)) {}

CheckpointFiles CheckpointDir::write(std::int64_t episodes, int stage,
                                     const std::function<void(const std::string&)>& save_agent,
                                     const std::string& state_bytes,
                                     const std::string& config_yaml) {
  fs::create_directories(dir_);
  const auto previous = latest();
  CheckpointFiles f;
  f.generation = previous ? previous->generation + 1 : 1;
  f.episodes = episodes;
  f.stage = stage;
  const fs::path d(dir_);
  f.agent = (d / generationName("agent", f.generation, "bin")).string();
  f.state = (d / generationName("state", f.generation, "bin")).string();
  f.config = (d / generationName("config", f.generation, "yaml")).string();
  save_agent(f.agent);
  writeFileAtomically(f.state, state_bytes);
  writeFileAtomically(f.config, config_yaml);
  nlohmann::json m;
  m["format"] = kFormat;
  m["version"] = 1;
  m["generation"] = f.generation;
  m["episodes"] = episodes;
  m["stage"] = stage;
  for (const auto& [key, path] : {std::pair<const char*, const std::string&>{"agent", f.agent},
                                  {"state", f.state},
                                  {"config", f.config}}) {
    m["files"][key] = {{"name", fs::path(path).filename().string()},
                       {"bytes", fs::file_size(path)}};
  }
  writeFileAtomically(d / kManifest, m.dump(2) + "\n");
  removeOtherGenerations(d, f.generation);
  return f;
}

std::optional<CheckpointFiles> CheckpointDir::latest() const {
  const fs::path d(dir_);
  std::ifstream in(d / kManifest);
  if (!in) return std::nullopt;
  nlohmann::json m;
  try {
    in >> m;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("checkpoint manifest unreadable: " + std::string(e.what()));
  }
  if (m.value("format", "") != kFormat || m.value("version", 0) != 1) {
    throw std::runtime_error((d / kManifest).string() + " is not a reach-agent checkpoint");
  }
  CheckpointFiles f;
  f.generation = m.at("generation").get<int>();
  f.episodes = m.at("episodes").get<std::int64_t>();
  f.stage = m.value("stage", 0);
  std::string* paths[] = {&f.agent, &f.state, &f.config};
  const char* keys[] = {"agent", "state", "config"};
  for (int i = 0; i < 3; ++i) {
    const auto& entry = m.at("files").at(keys[i]);
    const fs::path p = d / entry.at("name").get<std::string>();
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    if (ec || size != entry.at("bytes").get<std::uintmax_t>()) {
      throw std::runtime_error("checkpoint file missing or damaged: " + p.string());
    }
    *paths[i] = p.string();
  }
  return f;
}

std::optional<std::string> CheckpointDir::locate(const std::string& dir) {
  for (const fs::path& p : {fs::path(dir), fs::path(dir) / "checkpoint"}) {
    if (fs::exists(p / kManifest)) return p.string();
  }
  return std::nullopt;
}

}  // namespace reach::agent
