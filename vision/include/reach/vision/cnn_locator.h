#pragma once
// The CNN extractor's network, a fully convolutional locator: 3x3 convolutions with ReLU (by
// default three, the first at stride 2) make a map of features, and one convolution of heads
// reads it. The first head is a heat map whose spatial soft-argmax is the image of the
// cylinder's centre: an expectation over the map, so sub-pixel by construction. The others are
// read out under the heat's attention: the centre's height (upright or lying) and how much of
// the cylinder is visible. The same network, on crops at full resolution, is the extractor's
// refiner (cnn_extractor.h). (Tried without gain, docs/vision.md: per-cell offsets read out the
// same way, as in CenterNet; the stride in the second convolution instead of the first; a
// coarser map at stride 4 with a fourth convolution.) Being convolutional it learns one
// detector that works wherever the cylinder stands, so a few thousand simulated frames are
// enough and no outside data set is needed.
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
  // The 3x3 convolutions: each one's output channels and stride (1 or 2).
  std::vector<int> channels = {8, 16, 16};
  std::vector<int> strides = {2, 1, 1};
  // The heads' square kernel (odd): wider heads see more of the arm around a cylinder.
  int head_kernel = 1;
  // The height readout r gives z = z_reference + z_scale * r.
  double z_reference = 1.12;
  double z_scale = 0.05;
  // Input pixels per cell of the heads' map.
  int mapStride() const;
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
  // The heads, one convolution: output channel kHeat is the heat map, the others the maps
  // read out under its attention.
  enum Readout { kHeight, kVisible, kReadouts };
  static constexpr int kHeat = kReadouts, kHeadChannels = kReadouts + 1;

  std::vector<nn::Conv2d<T>> convs_;
  nn::Conv2d<T> heads_;
  nn::SpatialSoftArgmax<T> softargmax_;
  // acts_[0] the input, acts_[i + 1] convolution i's output; d_acts_ their gradients.
  std::vector<Matrix> acts_, d_acts_;
  Matrix head_maps_, d_head_maps_, heat_map_, dr_;
  std::array<Matrix, kReadouts> maps_, d_maps_;
  Matrix uv_, readouts_;  // readouts_: kReadouts x batch
  Matrix d_heat_;
};

// The configuration as model files keep it. read throws std::runtime_error for values out of
// range (a file that lies must not allocate a huge network).
void writeCnnConfig(nn::BinaryWriter& w, const CnnConfig& c);
CnnConfig readCnnConfig(nn::BinaryReader& r);

extern template class BasicCnnLocator<float>;
extern template class BasicCnnLocator<double>;
using CnnLocator = BasicCnnLocator<float>;

}  // namespace reach::vision
