#pragma once
// The checksum of Reach's files (archives of trained networks, checkpoint manifests): 64-bit
// FNV-1a. It guards against damage (flipped bits, truncation, a file swapped for another), not
// against tampering.
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace reach {

inline std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

// 16 lowercase hex digits, as manifests keep it.
inline std::string checksumHex(std::uint64_t sum) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(sum));
  return buf;
}

}  // namespace reach
