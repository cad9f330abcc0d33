#include "appearance_grid.h"

#include <filesystem>
#include <vector>

#include "frame_recorder.h"
#include "reach/vision/dataset.h"
#include "reach/vision/pictures.h"

namespace reach::vision {

png::RgbImage appearanceGrid(const std::string& server, const rpc::ClientSecurity& security,
                             const AppearanceGridOptions& options) {
  namespace fs = std::filesystem;
  std::vector<png::RgbImage> cells;
  for (const char* preset : {"none", "mild", "strong"}) {
    RecordOptions o;
    o.out = (fs::path(options.scratch_dir) / preset).string();
    fs::remove_all(o.out);
    o.frames = options.columns;
    o.background = 0;
    o.sessions = options.columns;
    o.seed = options.seed;  // the same episodes in every row: only the look differs
    o.visibility = false;
    o.appearance = preset;
    recordDataset(server, security, o);
    const Dataset data = Dataset::open(o.out);
    for (std::size_t i = 0; i < data.size(); ++i) {
      Marks m;
      m.caption = i == 0 ? std::string(preset) : std::string();
      cells.push_back(annotatedFrame(data.frame(i), m, 3));
    }
    fs::remove_all(o.out);
  }
  return tile(cells, options.columns);
}

}  // namespace reach::vision
