#include "reach/nn/archive_file.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "reach/common/atomic_file.h"
#include "reach/common/checksum.h"

namespace reach::nn {

void saveArchiveFile(const std::string& path, const ArchiveFormat& format,
                     const std::function<void(BinaryWriter&)>& body) {
  BinaryWriter w;
  w.tag(format.magic);
  w.pod(format.version);
  body(w);
  std::string bytes = w.bytes();
  const std::uint64_t sum = fnv1a64(bytes);
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  writeFileAtomically(path, bytes);
}

void loadArchiveFile(const std::string& path, const ArchiveFormat& format,
                     const std::function<void(BinaryReader&)>& body) {
  loadArchiveFile(path, format, [&](BinaryReader& r, std::uint32_t) { body(r); });
}

void loadArchiveFile(const std::string& path, const ArchiveFormat& format,
                     const std::function<void(BinaryReader&, std::uint32_t version)>& body) {
  const std::string prefix = std::string(format.kind) + " " + path + ": ";
  std::string bytes;
  try {
    bytes = loadBytes(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read the " + std::string(format.kind) + " " + path + ": " +
                             e.what());
  }
  const auto fail = [&](const std::string& why) { return std::runtime_error(prefix + why); };
  if (bytes.size() < sizeof(std::uint64_t) + 8) {
    throw fail("too short to be a " + std::string(format.kind));
  }
  try {
    std::uint32_t version = 0;
    {
      // The header alone, to know whether a checksum follows.
      const std::size_t header = 4 + std::strlen(format.magic) + 4;
      BinaryReader head(bytes.substr(0, std::min(bytes.size(), header)));
      head.expectTag(format.magic);
      version = head.pod<std::uint32_t>();
    }
    const bool old = format.unchecked_version > 0 && version == format.unchecked_version;
    if (version != format.version && !old) {
      throw fail("format version " + std::to_string(version) + ", this build reads " +
                 std::to_string(format.version));
    }
    if (!old) {
      std::uint64_t stored = 0;
      std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
      bytes.resize(bytes.size() - sizeof stored);
      if (fnv1a64(bytes) != stored) throw fail("damaged (the checksum does not match)");
    }
    BinaryReader r(std::move(bytes));
    r.expectTag(format.magic);
    r.pod<std::uint32_t>();
    body(r, version);
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.rfind(prefix, 0) == 0) throw;
    throw fail(what);
  }
}

void checkNetworkFits(const BinaryReader& r, std::int64_t weights, std::int64_t activations) {
  if (activations < 0 || activations > kMaxFileActivations) {
    throw std::runtime_error("the network it describes has " + std::to_string(activations) +
                             " activations per frame, over the limit of " +
                             std::to_string(kMaxFileActivations));
  }
  const std::uint64_t bytes = static_cast<std::uint64_t>(weights) * sizeof(float);
  if (weights < 0 || bytes > r.remaining()) {
    throw std::runtime_error("the network it describes has " + std::to_string(weights) +
                             " weights, more than the " + std::to_string(r.remaining()) +
                             " bytes left in the file hold");
  }
}

}  // namespace reach::nn
