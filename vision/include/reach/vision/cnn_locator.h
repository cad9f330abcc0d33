#pragma once
// The CNN extractor's network, a fully convolutional locator: three convolutions (the first
// at stride 2) make a map of features at half the frame's resolution, and 1x1 heads read it.
// The first head is a heat map whose spatial soft-argmax is the image of the cylinder's
// centre: an expectation over the map, so sub-pixel by construction. The others are read
// out under the heat's attention: the centre's height (upright or lying) and how much of the
// cylinder is visible. (Tried without gain, docs/vision.md: per-cell offsets read out the
// same way, as in CenterNet; the stride in the second convolution instead of the first.) Being
// convolutional it learns one detector that works wherever the cylinder stands, so a few thousand
// simulated frames are enough and no outside data set is needed.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "reach/nn/binary_io.h"
#include "reach/nn/conv2d.h"
#include "reach/nn/spatial_softargmax.h"

namespace reach::vision {

struct CnnConfig {
  int width = 120, height = 120;
  int channels1 = 8, channels2 = 16, channels3 = 16;
  // The height readout r gives z = z_reference + z_scale * r.
  double z_reference = 1.12;
  double z_scale = 0.05;
};

// Float for training and inference; double instantiated for the gradient tests.
template <typename T>
class BasicCnnLocator {
 public:
  using Matrix = nn::Mat<T>;
  BasicCnnLocator(const CnnConfig& config, int max_batch);
  void init(Rng& rng);

  const CnnConfig& config() const { return config_; }
  int maxBatch() const { return max_batch_; }
  // Frame b of the next forward: width x height RGB8, row-major.
  void setInput(int b, const std::uint8_t* rgb);
  void forward(int batch);

  // Of sample b after forward: the centre's image (pixels), its height (m), the visible
  // share (0..1) and the attention's spread (pixels, RMS distance from its mean).
  Eigen::Vector2d pixel(int b) const { return uv_.col(b).template cast<double>(); }
  double z(int b) const { return config_.z_reference + config_.z_scale * readouts_(kHeight, b); }
  double visibleLogit(int b) const { return readouts_(kVisible, b); }
  double visible(int b) const;
  double spread(int b) const;

  // Backpropagates d(loss)/d(pixel) (2 x batch), d(loss)/d(z) and d(loss)/d(visible logit)
  // (1 x batch each); gradients accumulate until zeroGrad().
  void backward(int batch, const Matrix& duv, const Matrix& dz, const Matrix& dvis_logit);
  void zeroGrad();
  std::vector<nn::ParamView<T>> params();
  Eigen::Index numParams();
  // Multiply-accumulates of one frame's forward pass.
  double macsPerFrame() const;

  // Replicas for data-parallel training: same parameters, own activations.
  void copyParamsFrom(BasicCnnLocator& other);
  void addGradsFrom(BasicCnnLocator& other);

  void save(nn::BinaryWriter& w) const;
  // Throws std::runtime_error when the archive holds another network.
  void load(nn::BinaryReader& r);

 private:
  CnnConfig config_;
  int max_batch_;
  // The 1x1 heads that are read out under the attention, and their maps.
  enum Readout { kHeight, kVisible, kReadouts };

  nn::Conv2d<T> conv1_, conv2_, conv3_, heat_;
  std::array<nn::Conv2d<T>, kReadouts> heads_;
  nn::SpatialSoftArgmax<T> softargmax_;
  Matrix x0_, a1_, a2_, a3_, heat_map_;
  std::array<Matrix, kReadouts> maps_, d_maps_;
  Matrix uv_, readouts_;  // readouts_: kReadouts x batch
  Matrix d_heat_, d_a3_, d_a3_part_, d_a2_, d_a1_;
};

extern template class BasicCnnLocator<float>;
extern template class BasicCnnLocator<double>;
using CnnLocator = BasicCnnLocator<float>;

}  // namespace reach::vision
