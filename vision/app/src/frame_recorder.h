#pragma once
// `reach-vision dataset`: labelled top-view frames recorded from a reach-server over gRPC
// (BatchStep items that reset, optionally move the arm, and return their frame), written as
// a data set (reach/vision/dataset.h). gRPC stays in the .cc.
#include <cstdint>
#include <functional>
#include <string>

#include "reach/common/rpc_security.h"

namespace reach::vision {

struct RecordOptions {
  std::string out;
  int frames = 1000;
  std::string arm = "initial";     // initial: q = 0 (the paper's); random: uniform A3 targets
  std::string cylinder = "ghost";  // ghost | physical (the arm can push and topple it)
  double on_side = 0.0;            // share of frames whose cylinder is laid on its side
  int background = 20;             // frames without the target, arm at q = 0
  std::uint64_t seed = 1;
  int sessions = 16;       // frames rendered per batch (split over two threads)
  bool visibility = true;  // label each frame's visible fraction (one more render)
  // none | mild | strong: every frame its own draw (from its reset seed), with the draw, the
  // frame's camera and the same episode's frame without the target in the data set.
  std::string appearance = "none";
  bool hide_camera = false;  // frames report the nominal camera (a miscalibrated one)
};

struct RecordStats {
  int frames = 0;
  double seconds = 0.0;
  double framesPerSecond() const { return seconds > 0 ? frames / seconds : 0.0; }
};

// Throws std::invalid_argument for bad options, std::runtime_error when the server fails.
RecordStats recordDataset(const std::string& server, const rpc::ClientSecurity& security,
                          const RecordOptions& options,
                          const std::function<void(int done)>& progress = {});

}  // namespace reach::vision
