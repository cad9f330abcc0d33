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
  // Older versions still read, from files written before the format had its checksum (the
  // same layout without the trailer); 0: only `version`.
  std::uint32_t oldest_unchecked = 0;
};

void saveArchiveFile(const std::string& path, const ArchiveFormat& format,
                     const std::function<void(BinaryWriter&)>& body);
// Reads and checks path, then hands the archive after its version to body. Every error,
// body's included, is a std::runtime_error "KIND PATH: what is wrong".
void loadArchiveFile(const std::string& path, const ArchiveFormat& format,
                     const std::function<void(BinaryReader&)>& body);

}  // namespace reach::nn
