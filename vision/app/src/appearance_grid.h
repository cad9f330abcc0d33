#pragma once
// A montage of what the appearance presets do to the top-view frames: one row per preset
// (none, mild, strong), the same seeded episodes in each column, recorded from a live server.
#include <cstdint>
#include <string>

#include "reach/common/png.h"
#include "reach/common/rpc_security.h"

namespace reach::vision {

struct AppearanceGridOptions {
  int columns = 6;
  std::uint64_t seed = 1;
  std::string scratch_dir;  // recordings go here (one folder per preset), removed afterwards
};

png::RgbImage appearanceGrid(const std::string& server, const rpc::ClientSecurity& security,
                             const AppearanceGridOptions& options);

}  // namespace reach::vision
