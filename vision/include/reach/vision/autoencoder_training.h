#pragma once
// Training the feature-point autoencoder on frames alone: no target coordinates, no labels
// of any kind. The loss is a weighted squared reconstruction error over the downsampled
// frame, where a pixel that differs from the background counts foreground_weight times
// more. The background is the per-pixel median of the training frames themselves (the
// cylinder stands somewhere else in most of them), so it too needs no label. Under a plain
// loss the cylinder, under 5 % of the frame, is cheapest to erase: the paper's failure.
#include <cstdint>
#include <functional>
#include <vector>

#include "reach/vision/dataset.h"
#include "reach/vision/feature_point_autoencoder.h"

namespace reach::vision {

// Frames in memory, without their labels.
struct FrameSet {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // frames back to back, RGB8
  std::size_t count = 0;

  std::size_t size() const { return count; }
  const std::uint8_t* frame(std::size_t i) const {
    return pixels.data() + i * static_cast<std::size_t>(width) * height * 3;
  }
  // Frames [0, limit) of a data set (0: all); only the pictures are read.
  void add(const Dataset& data, std::size_t limit = 0);
  void add(const Frame& frame);
};

struct AutoencoderTrainOptions {
  AutoencoderConfig network;
  int epochs = 30;
  int batch = 32;
  double learning_rate = 2e-3;
  double final_learning_rate = 2e-5;
  int threads = 2;
  std::uint64_t seed = 1;
  double foreground_weight = 50.0;     // extra weight of a pixel unlike the background
  double foreground_threshold = 0.08;  // its largest channel difference (0..1 units)
};

// The reconstruction target's background (median of up to 501 frames) and each frame's
// foreground mask follow from the frames alone.
struct ReconstructionTargets {
  std::vector<float> background;         // reconSize() values
  std::vector<float> targets;            // reconSize() per frame
  std::vector<std::uint8_t> foreground;  // reconSize() / 3 per frame: differs from background
  int recon_size = 0;
  ReconstructionTargets(const FrameSet& frames, const AutoencoderConfig& network,
                        double foreground_threshold);
  const float* target(std::size_t i) const { return targets.data() + i * recon_size; }
  const std::uint8_t* mask(std::size_t i) const { return foreground.data() + i * (recon_size / 3); }
};

struct AutoencoderEpochLog {
  int epoch = 0;
  double loss = 0.0;
  // RMS reconstruction error over the foreground pixels (0..1 units), and what it would be
  // were the cylinder erased (the reconstruction showing the background there).
  double foreground_rms = 0.0, erased_rms = 0.0;
  double seconds = 0.0;
};

// Throws std::invalid_argument for an empty set or bad options.
FeaturePointAutoencoder trainAutoencoder(
    const FrameSet& frames, const AutoencoderTrainOptions& options,
    const std::function<void(const AutoencoderEpochLog&)>& progress = {});

// How a trained model reconstructs frames it never saw.
struct ReconstructionReport {
  std::size_t frames = 0;
  double foreground_rms = 0.0, erased_rms = 0.0, background_rms = 0.0;
  // The share of frames whose foreground is reconstructed closer to the frame than to the
  // background: the cylinder kept, not erased.
  double kept_share = 0.0;
};
ReconstructionReport evaluateReconstruction(FeaturePointAutoencoder& model, const FrameSet& frames,
                                            double foreground_threshold);

}  // namespace reach::vision
