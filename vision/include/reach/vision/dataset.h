#pragma once
// Labelled top-view frames in a folder a person can open:
//   DIR/meta.json         camera (intrinsics, pose), cylinder and table geometry, how it was made
//   DIR/index.csv         one row per frame: file, seed, target, cylinder axis, arm, joints, ...
//   DIR/frames/NNNNNN.png the frames
//   DIR/background/NNN.png frames without the target, arm at its initial pose (may be absent)
// The index and meta are written last and atomically: a folder without them is no data set.
#include <array>
#include <cstdint>
#include <mutex>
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
};

struct DatasetInfo {
  CameraView view;
  CylinderGeometry geometry;
  std::string arm = "initial";     // initial | random
  std::string cylinder = "ghost";  // ghost | physical
  double on_side_fraction = 0.0;   // share of frames whose cylinder was laid on its side
  std::uint64_t seed = 0;
  std::string server_version;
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
  // png: an encoded frame; the label's file is set here. Thread-safe.
  void addFrame(std::size_t index, FrameLabel label, const std::string& png);
  void addBackground(std::size_t index, const std::string& png);
  // Writes index.csv (rows in index order) and meta.json.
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
