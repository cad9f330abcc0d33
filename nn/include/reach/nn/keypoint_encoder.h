#pragma once
// A convolutional keypoint encoder (Levine et al. 2016; Finn et al. 2016): three 3x3
// convolutions (the first at stride 2, ReLU after the first two) make K heat maps at half the
// frame's resolution, and spatial soft-argmax (learnt temperature) turns each into a point,
// its expected image coordinates. The features are those points scaled to [-1, 1] over the
// frame (u, v per point): 2K numbers that say where things are. Used by the autoencoder of
// latent agents (vision/) and by actors that read pixels (rl/).
//
// Input: width x height RGB8 frames (row-major), mapped to pixel / 255 - 0.5. Scratch is
// sized for max_batch at construction; no call allocates. Float for training and inference;
// double instantiated for the gradient tests.
#include <cstdint>
#include <vector>

#include "reach/common/rng.h"
#include "reach/nn/binary_io.h"
#include "reach/nn/conv2d.h"
#include "reach/nn/param_view.h"
#include "reach/nn/spatial_softargmax.h"

namespace reach::nn {

struct KeypointEncoderConfig {
  int width = 120, height = 120;
  int channels1 = 16, channels2 = 16;
  int points = 8;
  bool operator==(const KeypointEncoderConfig&) const = default;
};

template <typename T>
class KeypointEncoder {
 public:
  // Throws std::invalid_argument for sizes out of range.
  KeypointEncoder(const KeypointEncoderConfig& config, int max_batch);
  void init(Rng& rng);

  const KeypointEncoderConfig& config() const { return config_; }
  int maxBatch() const { return max_batch_; }
  int featureSize() const { return 2 * config_.points; }
  int frameBytes() const { return config_.width * config_.height * 3; }

  // Frame b of the next forward.
  void setInput(int b, const std::uint8_t* rgb);
  // features (2K x batch) of the frames set.
  void forward(int batch);
  auto features(int batch) const { return features_.leftCols(batch); }
  // Point k of sample b in frame pixels.
  Eigen::Vector2d point(int b, int k) const {
    return {static_cast<double>(coords_(2 * k, b)), static_cast<double>(coords_(2 * k + 1, b))};
  }
  // Accumulates the parameter gradients from d(loss)/d(features) (2K x batch).
  void backward(int batch, const ConstMatRef<T>& dfeatures);
  void zeroGrad();
  std::vector<ParamView<T>> params();
  double macsPerFrame() const;

  void save(BinaryWriter& w) const;
  // Throws std::runtime_error when the archive holds an encoder of other sizes.
  void load(BinaryReader& r);

 private:
  KeypointEncoderConfig config_;
  int max_batch_;
  Conv2d<T> conv1_, conv2_, conv3_;
  SpatialSoftArgmax<T> softargmax_;
  Mat<T> x0_, a1_, a2_, heat_, coords_, features_;
  Mat<T> d_heat_, d_a2_, d_a1_, d_coords_;
};

extern template class KeypointEncoder<float>;
extern template class KeypointEncoder<double>;

}  // namespace reach::nn
