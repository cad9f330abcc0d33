#include "reach/agent/checkpoint.h"

#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <tuple>

#include "reach/common/atomic_file.h"
#include "reach/common/checksum.h"
#include "reach/common/file_checks.h"
#include "reach/nn/binary_io.h"

namespace fs = std::filesystem;

namespace reach::agent {
namespace {

constexpr const char* kManifest = "MANIFEST.json";
constexpr const char* kFormat = "reach-agent-checkpoint";
// Version 3 adds the manifest's own checksum, version 2 each file's; versions 1 and 2 still
// load (their values are range-checked all the same).
constexpr int kVersion = 3;
constexpr const char* kSelfChecksum = "manifest_fnv1a64";
// A manifest is a few hundred bytes; anything far larger is not one.
constexpr std::uintmax_t kMaxManifestBytes = 64 * 1024;
// generationName() writes six digits.
constexpr std::int64_t kMaxGeneration = 999999;
constexpr std::int64_t kMaxStage = 1000;

const char* const kStems[] = {"agent", "state", "config"};
const char* const kExtensions[] = {"bin", "bin", "yaml"};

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

// The checksum of a manifest object without its own checksum. nlohmann's objects keep their
// keys sorted, so dump() is canonical.
std::string selfChecksumOf(nlohmann::json m) {
  m.erase(kSelfChecksum);
  return checksumHex(fnv1a64(m.dump()));
}

[[noreturn]] void badManifest(const std::string& manifest, const std::string& what) {
  throw std::runtime_error(manifest + ": " + what);
}

// An integer member in [lo, hi]; anything else (absent, a string, 1.5, out of range) throws.
// label names the member in messages (files.agent.bytes).
std::int64_t integerIn(const std::string& manifest, const nlohmann::json& m, const char* key,
                       std::int64_t lo, std::int64_t hi, const std::string& label = {}) {
  const std::string name = label.empty() ? key : label;
  const auto it = m.find(key);
  if (it == m.end() || !it->is_number_integer())
    badManifest(manifest, name + " must be an integer");
  if (it->is_number_unsigned() && it->get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) {
    badManifest(manifest, name + " = " + std::to_string(it->get<std::uint64_t>()) + ", too large");
  }
  const auto v = it->get<std::int64_t>();
  if (v < lo || v > hi) {
    badManifest(manifest, name + " = " + std::to_string(v) + ", must be in " + std::to_string(lo) +
                              ".." + std::to_string(hi));
  }
  return v;
}

void checkHeader(const std::string& manifest, const nlohmann::json& m) {
  if (!m.is_object() || !m.contains("format") || m["format"] != kFormat) {
    badManifest(manifest, "not a reach-agent checkpoint manifest");
  }
  const auto v = integerIn(manifest, m, "version", 1, std::numeric_limits<std::int64_t>::max());
  if (v > kVersion) {
    badManifest(manifest, "checkpoint version " + std::to_string(v) + ", this build reads 1 to " +
                              std::to_string(kVersion));
  }
  // Whatever the version says: a manifest that has its checksum is held to it.
  if (m.contains(kSelfChecksum)) {
    if (!m[kSelfChecksum].is_string() || m[kSelfChecksum] != selfChecksumOf(m)) {
      badManifest(manifest, "damaged (its own checksum does not match its contents)");
    }
  } else if (v >= 3) {
    badManifest(manifest, "damaged (version 3 without its own checksum)");
  }
}

// One of the files the manifest names, sized and (checksum_file) read and checksummed.
std::string checkedFile(const fs::path& d, const std::string& manifest, const nlohmann::json& m,
                        int i, int generation, bool checksum_file) {
  const auto files = m.find("files");
  if (files == m.end() || !files->is_object() || !files->contains(kStems[i]) ||
      !(*files)[kStems[i]].is_object()) {
    badManifest(manifest, std::string("files.") + kStems[i] + " missing");
  }
  const nlohmann::json& entry = (*files)[kStems[i]];
  // The manifest names this generation's files beside it, nothing else.
  const std::string expected = generationName(kStems[i], generation, kExtensions[i]);
  if (!entry.contains("name") || entry["name"] != expected) {
    badManifest(manifest, std::string("files.") + kStems[i] + ".name must be " + expected);
  }
  const std::string key = std::string("files.") + kStems[i];
  const auto bytes = integerIn(manifest, entry, "bytes", 0,
                               std::numeric_limits<std::int64_t>::max(), key + ".bytes");
  const fs::path p = d / expected;
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  if (ec || size != static_cast<std::uintmax_t>(bytes)) {
    throw std::runtime_error("checkpoint file missing or of the wrong size: " + p.string());
  }
  if (!entry.contains("fnv1a64")) return p.string();
  if (!entry["fnv1a64"].is_string()) badManifest(manifest, key + ".fnv1a64 must be a string");
  if (checksum_file && checksumHex(fnv1a64(nn::loadBytes(p.string()))) != entry["fnv1a64"]) {
    throw std::runtime_error(
        "checkpoint file damaged (its checksum does not match the manifest's): " + p.string());
  }
  return p.string();
}

// The files a parsed manifest names in d, every value checked.
CheckpointFiles fromManifest(const fs::path& d, const nlohmann::json& m, bool checksum_files) {
  CheckpointFiles f;
  f.manifest = (d / kManifest).string();
  checkHeader(f.manifest, m);
  f.generation = static_cast<int>(integerIn(f.manifest, m, "generation", 1, kMaxGeneration));
  f.episodes = integerIn(f.manifest, m, "episodes", 0, std::numeric_limits<std::int64_t>::max());
  // Version 1 manifests of single-stage runs may lack the stage.
  f.stage =
      m.contains("stage") ? static_cast<int>(integerIn(f.manifest, m, "stage", 0, kMaxStage)) : 0;
  std::string* paths[] = {&f.agent, &f.state, &f.config};
  for (int i = 0; i < 3; ++i) {
    *paths[i] = checkedFile(d, f.manifest, m, i, f.generation, checksum_files);
  }
  return f;
}

}  // namespace

CheckpointDir::CheckpointDir(std::string dir) : dir_(std::move(dir)) {}

CheckpointFiles CheckpointDir::write(std::int64_t episodes, int stage,
                                     const std::function<void(const std::string&)>& save_agent,
                                     const std::string& state_bytes,
                                     const std::string& config_yaml) {
  fs::create_directories(dir_);
  const auto previous = peek();
  CheckpointFiles f;
  f.generation = previous ? previous->generation + 1 : 1;
  f.episodes = episodes;
  f.stage = stage;
  const fs::path d(dir_);
  f.manifest = (d / kManifest).string();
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
  m[kSelfChecksum] = selfChecksumOf(m);
  writeFileAtomically(f.manifest, m.dump(2) + "\n");
  removeOtherGenerations(d, f.generation);
  return f;
}

std::optional<CheckpointFiles> CheckpointDir::latest() const { return read(true); }
std::optional<CheckpointFiles> CheckpointDir::peek() const { return read(false); }

std::optional<CheckpointFiles> CheckpointDir::read(bool checksum_files) const {
  const fs::path d(dir_);
  const fs::path manifest = d / kManifest;
  std::error_code ec;
  if (!fs::exists(manifest, ec)) return std::nullopt;
  if (const auto problem = fileProblem(manifest, kMaxManifestBytes)) {
    badManifest(manifest.string(), "not a checkpoint manifest (" + *problem + ")");
  }
  const std::string text = nn::loadBytes(manifest.string());
  const nlohmann::json m = nlohmann::json::parse(text, nullptr, false);
  if (m.is_discarded()) badManifest(manifest.string(), "not a readable checkpoint manifest");
  return fromManifest(d, m, checksum_files);
}

void checkStageInConfig(const CheckpointFiles& files, int stages) {
  if (files.stage >= stages) {
    throw std::runtime_error(files.manifest + ": stage " + std::to_string(files.stage) +
                             ", but the config has " + std::to_string(stages) +
                             " stage(s): the manifest is damaged or belongs to another config");
  }
}

std::optional<std::string> CheckpointDir::locate(const std::string& dir) {
  for (const fs::path& p : {fs::path(dir), fs::path(dir) / "checkpoint"}) {
    if (fs::exists(p / kManifest)) return p.string();
  }
  return std::nullopt;
}

}  // namespace reach::agent
