#pragma once
// The file format of trained networks: a tagged archive (magic, version, the owner's bytes)
// followed by a 64-bit FNV-1a checksum of everything before it, written atomically. One format
// for agents (rl/), the CNN extractor and the autoencoder (vision/), so a damaged, truncated or
// foreign file gets the same clear refusal from each.
#include <cstdint>
#include <functional>
#include <string>

#include "reach/nn/binary_io.h"

namespace reach::nn {

struct ArchiveFormat {
  const char* kind;   // for messages: "CNN model", "agent file"
  const char* magic;  // the archive's first tag
  std::uint32_t version;
  // An older version still read, from files written before the format had its checksum (no
  // trailer; the body is told the version); 0: none.
  std::uint32_t unchecked_version = 0;
};

void saveArchiveFile(const std::string& path, const ArchiveFormat& format,
                     const std::function<void(BinaryWriter&)>& body);
// Reads and checks path, then hands the archive after its version to body. Every error,
// body's included, is a std::runtime_error "KIND PATH: what is wrong".
void loadArchiveFile(const std::string& path, const ArchiveFormat& format,
                     const std::function<void(BinaryReader&)>& body);
// The same, body also given the file's version (format.version or format.unchecked_version).
void loadArchiveFile(const std::string& path, const ArchiveFormat& format,
                     const std::function<void(BinaryReader&, std::uint32_t version)>& body);

// One sample's activations a network built from a file's sizes may have: 2^26 values
// (256 MiB of floats), hundreds of times what Reach's networks use (the CNN's default: 0.2 M).
inline constexpr std::int64_t kMaxFileActivations = std::int64_t{1} << 26;

// Before a network is built from sizes read from r: at least `weights` 4-byte values must be
// left in the file, and `activations` (per sample) within kMaxFileActivations, so that a short
// file that lies cannot allocate gigabytes. Throws std::runtime_error saying which.
void checkNetworkFits(const BinaryReader& r, std::int64_t weights, std::int64_t activations);

}  // namespace reach::nn
