#include "reach/vision/feature_point_autoencoder.h"

#include <cstdint>
#include <optional>
#include <stdexcept>

#include "reach/nn/archive_file.h"
#include "reach/vision/frame.h"

namespace reach::vision {
namespace {

nn::KeypointEncoderConfig encoderConfig(const AutoencoderConfig& c) {
  return {c.width, c.height, c.channels1, c.channels2, c.points};
}

void checkConfig(const AutoencoderConfig& c) {
  if (c.width < 8 || c.height < 8 || c.width > 4096 || c.height > 4096) {
    throw std::invalid_argument("autoencoder: frame size out of range");
  }
  if (c.downsample < 1 || c.width % c.downsample || c.height % c.downsample) {
    throw std::invalid_argument("autoencoder: the downsampling factor must divide the frame");
  }
  // The convolutions' and points' sizes are the keypoint encoder's to check.
  if (c.decoder_hidden < 1 || c.decoder_hidden > 1024) {
    throw std::invalid_argument("autoencoder: decoder size out of range");
  }
}

}  // namespace

template <typename T>
void downsampleFrame(const AutoencoderConfig& c, const std::uint8_t* rgb, T* out) {
  const int d = c.downsample;
  const T scale = T(1) / (T(255) * d * d);
  forEachBlockSum(rgb, c.width, c.height, d,
                  [&](int i, int sum) { out[i] = static_cast<T>(sum) * scale - T(0.5); });
}

template <typename T>
BasicFeaturePointAutoencoder<T>::BasicFeaturePointAutoencoder(const AutoencoderConfig& c,
                                                              int max_batch)
    : config_((checkConfig(c), c)),
      max_batch_(max_batch),
      encoder_(encoderConfig(c), max_batch),
      decoder_(nn::mlpWidths(2 * c.points, {c.decoder_hidden, c.decoder_hidden}, reconSize()),
               nn::Activation::kRelu, nn::Activation::kIdentity, max_batch) {}

template <typename T>
void BasicFeaturePointAutoencoder<T>::init(Rng& rng) {
  encoder_.init(rng);
  decoder_.init(rng);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::setInput(int b, const std::uint8_t* rgb) {
  encoder_.setInput(b, rgb);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::encode(int batch) {
  encoder_.forward(batch);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::forward(int batch) {
  encode(batch);
  decoder_.forward(encoder_.features(batch));
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::backward(int batch, const Matrix& drecon) {
  decoder_.gradOutput(batch) = drecon.leftCols(batch);
  decoder_.backward(batch, true, true);
  encoder_.backward(batch, decoder_.inputGrad(batch));
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::zeroGrad() {
  encoder_.zeroGrad();
  decoder_.zeroGrad();
}

template <typename T>
std::vector<nn::ParamView<T>> BasicFeaturePointAutoencoder<T>::params() {
  std::vector<nn::ParamView<T>> p = encoder_.params();
  for (const auto& v : decoder_.params()) p.push_back(v);
  return p;
}

template <typename T>
Eigen::Index BasicFeaturePointAutoencoder<T>::numParams() {
  return nn::countParams(params());
}

template <typename T>
double BasicFeaturePointAutoencoder<T>::encoderMacsPerFrame() const {
  return encoder_.macsPerFrame();
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::copyParamsFrom(BasicFeaturePointAutoencoder& other) {
  nn::copyParams(other.params(), params());
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::addGradsFrom(BasicFeaturePointAutoencoder& other) {
  nn::addGrads(other.params(), params());
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::save(nn::BinaryWriter& w) const {
  w.tag("feature_point_autoencoder");
  encoder_.save(w);
  decoder_.save(w);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::load(nn::BinaryReader& r) {
  r.expectTag("feature_point_autoencoder");
  encoder_.load(r);
  decoder_.load(r);
}

template class BasicFeaturePointAutoencoder<float>;
template class BasicFeaturePointAutoencoder<double>;
template void downsampleFrame<float>(const AutoencoderConfig&, const std::uint8_t*, float*);
template void downsampleFrame<double>(const AutoencoderConfig&, const std::uint8_t*, double*);

namespace {
constexpr nn::ArchiveFormat kFormat{"autoencoder model", "reach-feature-point-autoencoder", 2};

// What the sizes read from a file would allocate, counted before anything is (the network:
// keypoint_encoder.h's three 3x3 convolutions, the first at stride 2, then the decoder MLP).
void checkFits(const AutoencoderConfig& c, const nn::BinaryReader& r) {
  try {
    checkConfig(c);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  for (int v : {c.channels1, c.channels2, c.points}) {
    if (v < 1 || v > 1024) throw std::runtime_error("a layer size out of range (1..1024)");
  }
  const std::int64_t frame = std::int64_t{c.width} * c.height;
  const std::int64_t map = std::int64_t{(c.width - 1) / 2 + 1} * ((c.height - 1) / 2 + 1);
  const std::int64_t recon = std::int64_t{c.width / c.downsample} * (c.height / c.downsample) * 3;
  const std::int64_t hidden = c.decoder_hidden;
  const std::int64_t weights = 27 * c.channels1 + 9 * c.channels1 * c.channels2 +
                               9 * c.channels2 * c.points +
                               hidden * (2 * c.points + hidden + recon);
  const std::int64_t activations =
      3 * frame + map * (c.channels1 + c.channels2 + c.points) + 2 * hidden + recon;
  nn::checkNetworkFits(r, weights, activations);
}

}  // namespace

void saveAutoencoderModel(const std::string& path, const FeaturePointAutoencoder& model) {
  nn::saveArchiveFile(path, kFormat, [&](nn::BinaryWriter& w) {
    const AutoencoderConfig& c = model.config();
    for (int v :
         {c.width, c.height, c.channels1, c.channels2, c.points, c.decoder_hidden, c.downsample}) {
      w.pod(static_cast<std::int32_t>(v));
    }
    model.save(w);
  });
}

FeaturePointAutoencoder loadAutoencoderModel(const std::string& path, int max_batch) {
  std::optional<FeaturePointAutoencoder> model;
  nn::loadArchiveFile(path, kFormat, [&](nn::BinaryReader& r) {
    AutoencoderConfig c;
    for (int* v : {&c.width, &c.height, &c.channels1, &c.channels2, &c.points, &c.decoder_hidden,
                   &c.downsample}) {
      *v = r.pod<std::int32_t>();
    }
    checkFits(c, r);
    try {
      model.emplace(c, max_batch);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
    model->load(r);
    if (!r.atEnd()) throw std::runtime_error("trailing bytes after the network");
  });
  return std::move(*model);
}

}  // namespace reach::vision
