#include "model_file.h"

#include <cstring>
#include <stdexcept>
#include <string_view>

#include "reach/common/atomic_file.h"

namespace reach::vision {
namespace {

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace

void saveModelFile(const std::string& path, const ModelFormat& format,
                   const std::function<void(nn::BinaryWriter&)>& body) {
  nn::BinaryWriter w;
  w.tag(format.magic);
  w.pod(format.version);
  body(w);
  std::string bytes = w.bytes();
  const std::uint64_t sum = fnv1a(bytes);
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  writeFileAtomically(path, bytes);
}

void loadModelFile(const std::string& path, const ModelFormat& format,
                   const std::function<void(nn::BinaryReader&)>& body) {
  const std::string prefix = std::string(format.kind) + " " + path + ": ";
  std::string bytes;
  try {
    bytes = nn::loadBytes(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read the " + std::string(format.kind) + " " + path + ": " +
                             e.what());
  }
  const auto fail = [&](const std::string& why) { return std::runtime_error(prefix + why); };
  if (bytes.size() < sizeof(std::uint64_t) + 8) throw fail("too short to be a model");
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
  bytes.resize(bytes.size() - sizeof stored);
  try {
    nn::BinaryReader r(bytes);
    r.expectTag(format.magic);
    if (const auto v = r.pod<std::uint32_t>(); v != format.version) {
      throw fail("format version " + std::to_string(v) + ", this build reads " +
                 std::to_string(format.version));
    }
    if (fnv1a(bytes) != stored) throw fail("damaged (the checksum does not match)");
    body(r);
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.rfind(prefix, 0) == 0) throw;
    throw fail(what);
  }
}

}  // namespace reach::vision
