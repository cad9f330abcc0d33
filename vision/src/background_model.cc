#include "reach/vision/background_model.h"

#include <cmath>
#include <stdexcept>

#include "reach/common/png.h"

namespace reach::vision {

void BackgroundModel::add(const Frame& frame) {
  frame.validate();
  if (frames_ == 0) {
    width_ = frame.view.width;
    height_ = frame.view.height;
    sum_.assign(frame.rgb.size(), 0.0);
  } else if (frame.view.width != width_ || frame.view.height != height_) {
    throw std::invalid_argument(
        "background frames differ in size: " + std::to_string(frame.view.width) + "x" +
        std::to_string(frame.view.height) + " after " + std::to_string(width_) + "x" +
        std::to_string(height_));
  }
  for (std::size_t i = 0; i < sum_.size(); ++i) sum_[i] += frame.rgb[i];
  ++frames_;
  mean_valid_ = false;
}

const std::vector<std::uint8_t>& BackgroundModel::mean() const {
  if (frames_ == 0) throw std::logic_error("background model without frames");
  if (!mean_valid_) {
    mean_.resize(sum_.size());
    for (std::size_t i = 0; i < sum_.size(); ++i) {
      mean_[i] = static_cast<std::uint8_t>(std::lround(sum_[i] / frames_));
    }
    mean_valid_ = true;
  }
  return mean_;
}

void BackgroundModel::save(const std::string& png_path) const {
  png::writeFile(png_path, {width_, height_, mean()});
}

BackgroundModel BackgroundModel::load(const std::string& png_path) {
  const png::RgbImage image = png::readFile(png_path);
  BackgroundModel m;
  m.width_ = image.width;
  m.height_ = image.height;
  m.frames_ = 1;
  m.sum_.assign(image.rgb.begin(), image.rgb.end());
  return m;
}

}  // namespace reach::vision
