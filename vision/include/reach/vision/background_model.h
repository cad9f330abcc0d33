#pragma once
// The classical pipeline's background: the per-pixel mean colour of frames without the
// target (the paper's "mean of images without the cylinder"), taken with the arm at its
// initial pose. Saved as a PNG a person can open.
#include <cstdint>
#include <string>
#include <vector>

#include "reach/vision/frame.h"

namespace reach::vision {

class BackgroundModel {
 public:
  // Adds one frame without the target; every frame must match the first one's size.
  // Throws std::invalid_argument otherwise.
  void add(const Frame& frame);
  int frames() const { return frames_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // The mean colour, rounded: 3 bytes per pixel, row-major. Throws std::logic_error when no
  // frame was added.
  const std::vector<std::uint8_t>& mean() const;

  void save(const std::string& png_path) const;
  // Throws std::invalid_argument naming the file when it is not a readable PNG.
  static BackgroundModel load(const std::string& png_path);

 private:
  int width_ = 0, height_ = 0, frames_ = 0;
  std::vector<double> sum_;
  mutable std::vector<std::uint8_t> mean_;
  mutable bool mean_valid_ = false;
};

}  // namespace reach::vision
