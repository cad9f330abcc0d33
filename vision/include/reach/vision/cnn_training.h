#pragma once
// Training the CNN locator in C++ on frames the simulator made: the image of the cylinder's
// centre (through the data set's camera), its height and its visible share are the labels.
// Data-parallel over threads (one replica of the network each, gradients summed), Adam with
// a cosine-decayed learning rate; every random draw flows from the seed.
#include <cstdint>
#include <functional>
#include <vector>

#include "reach/vision/cnn_locator.h"
#include "reach/vision/cylinder_silhouette.h"
#include "reach/vision/dataset.h"

namespace reach::vision {

// Frames and labels in memory.
struct TrainingSet {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // frames back to back, RGB8
  struct Label {
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // the centre's image, pixels
    double z = 0.0;
    double visible = 0.0;
    bool has_position = false;  // visible enough to train the position on
    CylinderPose pose;          // for the outline that occlusion augmentation covers
  };
  std::vector<Label> labels;
  CameraView view;
  CylinderGeometry geometry;
  std::vector<std::size_t> arm_frames;  // frames with the arm at a random pose
  double min_visible = 0.35;            // of the first add()

  std::size_t size() const { return labels.size(); }
  const std::uint8_t* frame(std::size_t i) const {
    return pixels.data() + i * static_cast<std::size_t>(width) * height * 3;
  }
  // Frames [0, limit) of a data set (0: all); frames less than min_visible visible teach
  // only the visible share. Throws std::invalid_argument for a data set of another size.
  void add(const Dataset& data, std::size_t limit = 0, double min_visible = 0.35);
  // Frames without the target (the data set's background): they teach "nothing here".
  void addBackgrounds(const Dataset& data);
};

struct CnnTrainOptions {
  CnnConfig network;
  int epochs = 40;
  int batch = 32;
  double learning_rate = 3e-3;
  double final_learning_rate = 5e-5;
  int threads = 2;
  std::uint64_t seed = 1;
  // Share of the samples showing a whole cylinder that get an arm drawn over part of it
  // (the arm of a frame at a random pose, shifted): partly hidden cylinders to learn from.
  double occlusion = 0.0;
  // Share that get it drawn behind the cylinder: a cylinder seen against the arm.
  double underlay = 0.0;
  // A refiner (crop > 0) learns on crop x crop pixels around the cylinder, placed up to
  // crop_jitter pixels off its centre; 0: the locator, on whole frames.
  int crop = 0;
  int crop_jitter = 4;
};

struct EpochLog {
  int epoch = 0;
  double loss = 0.0;
  double pixel_error = 0.0;  // mean |uv - label| over the epoch's positioned frames
  double seconds = 0.0;      // since training began
};

// Throws std::invalid_argument for an empty set or bad options.
CnnLocator trainCnn(const TrainingSet& data, const CnnTrainOptions& options,
                    const std::function<void(const EpochLog&)>& progress = {});

// The CNN extractor as reach-vision train-cnn makes it (docs/vision.md says why): a coarse
// locator on whole frames (its map at stride 4: it only has to find the crop), then a refiner
// on 40 x 40 crops at full resolution, three times the locator's epochs (its crops are
// cheap), both trained with arms drawn over (70 % of the refiner's whole cylinders, 30 % of the
// locator's) and behind (20 %) the cylinder.
struct CnnCascadeOptions {
  CnnTrainOptions locator, refiner;
  bool refine = true;  // false: the locator alone
};
CnnCascadeOptions defaultCascade(int epochs = 40, std::uint64_t seed = 1);

}  // namespace reach::vision
