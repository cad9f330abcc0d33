#pragma once
// A deep spatial autoencoder (Finn et al. 2016, "Deep spatial autoencoders for visuomotor
// learning"): three convolutions (the first at stride 2) make K heat maps, spatial soft-argmax
// turns each into a feature point (its expected image coordinates), and an MLP decoder
// rebuilds a downsampled frame from those 2K numbers alone. The points are the latent: a
// bottleneck of coordinates cannot store a denoised picture, only where things are, so the
// one thing that moves between frames (the cylinder) must get a point of its own if the
// decoder is to draw it. The training loss (autoencoder_training.h) weights the pixels that
// differ from the background, so erasing the cylinder (the paper's failure) costs more
// than any other error.
//
// Features are the points' coordinates scaled to [-1, 1] over the frame (u, v per point).
// Float for training and inference; double instantiated for the gradient tests.
#include <cstdint>
#include <vector>

#include "reach/nn/binary_io.h"
#include "reach/nn/keypoint_encoder.h"
#include "reach/nn/mlp.h"

namespace reach::vision {

struct AutoencoderConfig {
  int width = 120, height = 120;
  int channels1 = 16, channels2 = 16;
  int points = 8;            // K feature points, 2K latent features
  int decoder_hidden = 128;  // two hidden layers
  int downsample = 3;        // the reconstruction is (width/d x height/d) RGB, block means
  bool operator==(const AutoencoderConfig&) const = default;
};

template <typename T>
class BasicFeaturePointAutoencoder {
 public:
  using Matrix = nn::Mat<T>;
  BasicFeaturePointAutoencoder(const AutoencoderConfig& config, int max_batch);
  void init(Rng& rng);

  const AutoencoderConfig& config() const { return config_; }
  int maxBatch() const { return max_batch_; }
  int latentSize() const { return 2 * config_.points; }
  int reconWidth() const { return config_.width / config_.downsample; }
  int reconHeight() const { return config_.height / config_.downsample; }
  // Values of one reconstruction: reconWidth * reconHeight * 3, row-major RGB.
  int reconSize() const { return reconWidth() * reconHeight() * 3; }

  // Frame b of the next pass: width x height RGB8, row-major.
  void setInput(int b, const std::uint8_t* rgb);
  // The encoder alone (what an agent needs) or encoder and decoder (training).
  void encode(int batch);
  void forward(int batch);
  // After encode or forward: latentSize() x batch.
  auto latent(int batch) const { return encoder_.features(batch); }
  // After forward: reconSize() x batch, in the input's units (pixel / 255 - 0.5).
  auto reconstruction(int batch) const { return decoder_.output(batch); }
  // Point k of sample b in frame pixels.
  Eigen::Vector2d point(int b, int k) const { return encoder_.point(b, k); }

  // Backpropagates d(loss)/d(reconstruction) (reconSize() x batch) through decoder and
  // encoder; gradients accumulate until zeroGrad().
  void backward(int batch, const Matrix& drecon);
  void zeroGrad();
  std::vector<nn::ParamView<T>> params();
  Eigen::Index numParams();
  double encoderMacsPerFrame() const;

  // Replicas for data-parallel training: same parameters, own activations.
  void copyParamsFrom(BasicFeaturePointAutoencoder& other);
  void addGradsFrom(BasicFeaturePointAutoencoder& other);

  void save(nn::BinaryWriter& w) const;
  // Throws std::runtime_error when the archive holds a network of other sizes.
  void load(nn::BinaryReader& r);

 private:
  AutoencoderConfig config_;
  int max_batch_;
  nn::KeypointEncoder<T> encoder_;
  nn::Mlp<T> decoder_;
};

// The reconstruction target of a frame: block means of its pixels, pixel / 255 - 0.5, the
// layout of reconstruction(). out must hold config.width/d * config.height/d * 3 values.
template <typename T>
void downsampleFrame(const AutoencoderConfig& config, const std::uint8_t* rgb, T* out);

extern template class BasicFeaturePointAutoencoder<float>;
extern template class BasicFeaturePointAutoencoder<double>;
using FeaturePointAutoencoder = BasicFeaturePointAutoencoder<float>;

// Model files: a tagged archive with the sizes and weights and a checksum of the whole
// (reach/nn/archive_file.h). Loading throws std::runtime_error naming the file and what is wrong.
void saveAutoencoderModel(const std::string& path, const FeaturePointAutoencoder& model);
FeaturePointAutoencoder loadAutoencoderModel(const std::string& path, int max_batch);

}  // namespace reach::vision
