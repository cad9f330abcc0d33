#pragma once
// Labelled top-view frames in a folder a person can open:
//   DIR/meta.json         camera (intrinsics, pose), cylinder and table geometry, how it was made
//   DIR/index.csv         one row per frame: file, seed, target, cylinder axis, arm, joints, ...
//   DIR/frames/NNNNNN.png the frames
//   DIR/background/NNN.png frames without the target, arm at its initial pose (may be absent)
// Recorded with an appearance preset (every frame its own draw of light, surfaces, clutter,
// camera and sensor), also:
//   DIR/appearance.jsonl  one line per frame, in index order: the camera that took it (the
//                         nominal one when the perturbation is hidden) and the server's draw
//   DIR/empty/NNNNNN.png  the same episode's frame without the target (same look)
// The index and meta are written last and atomically: a folder without them is no data set.
#include <array>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "reach/vision/frame.h"

namespace reach::vision {

struct FrameLabel {
  std::string file;                                  // relative to the data set's folder
  std::uint64_t seed = 0;                            // the reset seed that drew the target
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // the cylinder's centre, world
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // its axis
  bool lying = false;           // on its side (placed so, or toppled by the arm)
  bool arm_moved = false;       // false: the arm at its initial pose (q = 0)
  std::array<double, 6> q{};    // joint positions
  double visible_fraction = 1;  // of the cylinder's pixels, as seen past the arm and edges
  // With an appearance: the frame's own camera (else the data set's), the draw (one JSON
  // object, as the server reported it) and the frame of the same episode without the target.
  std::optional<CameraView> view;
  std::string appearance;
  std::string empty_file;
};

struct DatasetInfo {
  CameraView view;
  CylinderGeometry geometry;
  std::string arm = "initial";     // initial | random
  std::string cylinder = "ghost";  // ghost | physical
  double on_side_fraction = 0.0;   // share of frames whose cylinder was laid on its side
  std::uint64_t seed = 0;
  std::string server_version;
  std::string appearance = "none";  // the preset the frames were drawn with
  bool camera_hidden = false;       // frames report the nominal camera (a miscalibration)
};

class Dataset {
 public:
  // Throws std::runtime_error naming the file (and line) for a missing or malformed part.
  static Dataset open(const std::string& dir);
  const DatasetInfo& info() const { return info_; }
  const std::vector<FrameLabel>& labels() const { return labels_; }
  std::size_t size() const { return labels_.size(); }
  // Reads frame i; throws std::runtime_error naming the file when it is unreadable or its
  // size differs from the camera's.
  Frame frame(std::size_t i) const;
  std::vector<std::string> backgroundFiles() const;  // absolute paths, sorted
  Frame loadFrame(const std::string& path) const;
  Frame loadFrame(const std::string& path, const CameraView& view) const;
  // The same episode's frame without the target (appearance data sets), else nullopt.
  std::optional<Frame> emptyFrame(std::size_t i) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  DatasetInfo info_;
  std::vector<FrameLabel> labels_;
};

class DatasetWriter {
 public:
  // Refuses (std::runtime_error) a folder that already holds a data set.
  DatasetWriter(std::string dir, DatasetInfo info);
  // png: an encoded frame; the label's file is set here, and its empty_file when empty_png
  // (the frame without the target) is given. Thread-safe.
  void addFrame(std::size_t index, FrameLabel label, const std::string& png,
                const std::string& empty_png = {});
  void addBackground(std::size_t index, const std::string& png);
  // Writes index.csv (rows in index order), appearance.jsonl when frames carry draws, and
  // meta.json.
  void finish();

 private:
  std::string dir_;
  DatasetInfo info_;
  std::vector<FrameLabel> labels_;
  std::mutex mu_;
  std::vector<std::uint8_t> present_;
  int backgrounds_ = 0;
};

std::string frameFileName(std::size_t index);

}  // namespace reach::vision
