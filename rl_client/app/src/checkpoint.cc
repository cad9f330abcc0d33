#include "reach/agent/checkpoint.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <tuple>

#include "reach/common/atomic_file.h"
#include "reach/common/checksum.h"
#include "reach/nn/binary_io.h"

namespace fs = std::filesystem;

namespace reach::agent {
namespace {

constexpr const char* kManifest = "MANIFEST.json";
constexpr const char* kFormat = "reach-agent-checkpoint";
// Version 2 keeps each file's checksum; version 1 manifests (sizes only) still load.
constexpr int kVersion = 2;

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

// The files a parsed manifest names in d, checked.
CheckpointFiles fromManifest(const fs::path& d, const nlohmann::json& m);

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
  m["version"] = kVersion;
  m["generation"] = f.generation;
  m["episodes"] = episodes;
  m["stage"] = stage;
  // The agent file is read back (save_agent wrote it); the others are the bytes just written.
  const std::string agent_bytes = nn::loadBytes(f.agent);
  for (const auto& [key, path, bytes] :
       {std::tuple<const char*, const std::string&, const std::string&>{"agent", f.agent,
                                                                        agent_bytes},
        {"state", f.state, state_bytes},
        {"config", f.config, config_yaml}}) {
    m["files"][key] = {{"name", fs::path(path).filename().string()},
                       {"bytes", bytes.size()},
                       {"fnv1a64", checksumHex(fnv1a64(bytes))}};
  }
  writeFileAtomically(d / kManifest, m.dump(2) + "\n");
  removeOtherGenerations(d, f.generation);
  return f;
}

std::optional<CheckpointFiles> CheckpointDir::latest() const {
  const fs::path d(dir_);
  const fs::path manifest = d / kManifest;
  std::ifstream in(manifest);
  if (!in) return std::nullopt;
  try {
    nlohmann::json m;
    in >> m;
    return fromManifest(d, m);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(manifest.string() + ": not a readable checkpoint manifest (" +
                             e.what() + ")");
  }
}

namespace {

CheckpointFiles fromManifest(const fs::path& d, const nlohmann::json& m) {
  const std::string manifest = (d / kManifest).string();
  if (!m.is_object() || m.value("format", "") != kFormat) {
    throw std::runtime_error(manifest + " is not a reach-agent checkpoint");
  }
  if (const int v = m.value("version", 0); v < 1 || v > kVersion) {
    throw std::runtime_error(manifest + ": checkpoint version " + std::to_string(v) +
                             ", this build reads 1 to " + std::to_string(kVersion));
  }
  CheckpointFiles f;
  f.generation = m.at("generation").get<int>();
  f.episodes = m.at("episodes").get<std::int64_t>();
  f.stage = m.value("stage", 0);
  std::string* paths[] = {&f.agent, &f.state, &f.config};
  const char* keys[] = {"agent", "state", "config"};
  for (int i = 0; i < 3; ++i) {
    const auto& entry = m.at("files").at(keys[i]);
    const std::string name = entry.at("name").get<std::string>();
    // The manifest names files beside it, nothing else.
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
      throw std::runtime_error(manifest + ": not a file name: " + name);
    }
    const fs::path p = d / name;
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    if (ec || size != entry.at("bytes").get<std::uintmax_t>()) {
      throw std::runtime_error("checkpoint file missing or of the wrong size: " + p.string());
    }
    if (entry.contains("fnv1a64") &&
        checksumHex(fnv1a64(nn::loadBytes(p.string()))) != entry.at("fnv1a64").get<std::string>()) {
      throw std::runtime_error(
          "checkpoint file damaged (its checksum does not match the "
          "manifest's): " +
          p.string());
    }
    *paths[i] = p.string();
  }
  return f;
}

}  // namespace

std::optional<std::string> CheckpointDir::locate(const std::string& dir) {
  for (const fs::path& p : {fs::path(dir), fs::path(dir) / "checkpoint"}) {
    if (fs::exists(p / kManifest)) return p.string();
  }
  return std::nullopt;
}

}  // namespace reach::agent
