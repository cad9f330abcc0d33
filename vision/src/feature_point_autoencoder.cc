#include "reach/vision/feature_point_autoencoder.h"

#include <optional>
#include <stdexcept>

#include "model_file.h"

namespace reach::vision {
namespace {

nn::Conv2dShape shape(int in, int out, int stride, int h, int w) {
  nn::Conv2dShape s;
  s.in_channels = in;
  s.out_channels = out;
  s.kernel = 3;
  s.stride = stride;
  s.padding = 1;
  s.in_height = h;
  s.in_width = w;
  return s;
}

// The stride-2 maps' cell (i, j) is centred on input pixel (2i, 2j): centre 2j + 0.5. A
// sharper start than beta = 1 (Finn et al. learn it too): over 3600 cells a flat softmax
// puts every point at the frame's centre, where no gradient tells them apart.
nn::SoftArgmaxOptions gridOptions() {
  nn::SoftArgmaxOptions o;
  o.grid = {0.5, 0.5, 2.0, 2.0};
  o.inverse_temperature = 4.0;
  o.learn_temperature = true;
  return o;
}

void checkConfig(const AutoencoderConfig& c) {
  if (c.width < 8 || c.height < 8 || c.width > 4096 || c.height > 4096) {
    throw std::invalid_argument("autoencoder: frame size out of range");
  }
  if (c.downsample < 1 || c.width % c.downsample || c.height % c.downsample) {
    throw std::invalid_argument("autoencoder: the downsampling factor must divide the frame");
  }
  for (int v : {c.channels1, c.channels2, c.points, c.decoder_hidden}) {
    if (v < 1 || v > 1024) throw std::invalid_argument("autoencoder: a layer size out of range");
  }
}

}  // namespace

template <typename T>
void downsampleFrame(const AutoencoderConfig& c, const std::uint8_t* rgb, T* out) {
  const int d = c.downsample, w = c.width / d, h = c.height / d;
  const T scale = T(1) / (T(255) * d * d);
  for (int i = 0; i < h; ++i) {
    for (int j = 0; j < w; ++j) {
      for (int ch = 0; ch < 3; ++ch) {
        int sum = 0;
        for (int y = i * d; y < (i + 1) * d; ++y) {
          for (int x = j * d; x < (j + 1) * d; ++x) sum += rgb[(y * c.width + x) * 3 + ch];
        }
        out[(i * w + j) * 3 + ch] = static_cast<T>(sum) * scale - T(0.5);
      }
    }
  }
}

template <typename T>
BasicFeaturePointAutoencoder<T>::BasicFeaturePointAutoencoder(const AutoencoderConfig& c,
                                                              int max_batch)
    : config_((checkConfig(c), c)),
      max_batch_(max_batch),
      conv1_(shape(3, c.channels1, 2, c.height, c.width)),
      conv2_(shape(c.channels1, c.channels2, 1, conv1_.shape().outHeight(),
                   conv1_.shape().outWidth())),
      conv3_(
          shape(c.channels2, c.points, 1, conv2_.shape().outHeight(), conv2_.shape().outWidth())),
      softargmax_(c.points, conv3_.shape().outHeight(), conv3_.shape().outWidth(), max_batch,
                  gridOptions()),
      decoder_(nn::mlpWidths(2 * c.points, {c.decoder_hidden, c.decoder_hidden}, reconSize()),
               nn::Activation::kRelu, nn::Activation::kIdentity, max_batch) {
  if (max_batch < 1) throw std::invalid_argument("autoencoder: max_batch must be positive");
  const Eigen::Index in = conv1_.inPixels() * max_batch, map = conv1_.outPixels() * max_batch;
  x0_ = Matrix::Zero(3, in);
  a1_ = d_a1_ = Matrix::Zero(c.channels1, map);
  a2_ = d_a2_ = Matrix::Zero(c.channels2, map);
  heat_ = d_heat_ = Matrix::Zero(c.points, map);
  coords_ = d_coords_ = features_ = Matrix::Zero(2 * c.points, max_batch);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::init(Rng& rng) {
  conv1_.init(nn::Init::kHe, rng);
  conv2_.init(nn::Init::kHe, rng);
  conv3_.init(nn::Init::kXavier, rng);
  decoder_.init(rng);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::setInput(int b, const std::uint8_t* rgb) {
  if (b < 0 || b >= max_batch_) throw std::out_of_range("autoencoder: sample beyond max_batch");
  const Eigen::Index n = conv1_.inPixels() * 3;
  T* dst = x0_.data() + b * n;
  for (Eigen::Index i = 0; i < n; ++i) dst[i] = static_cast<T>(rgb[i]) / T(255) - T(0.5);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::encode(int batch) {
  if (batch < 1 || batch > max_batch_) throw std::out_of_range("autoencoder: batch");
  const Eigen::Index in = conv1_.inPixels() * batch, map = conv1_.outPixels() * batch;
  conv1_.forward(x0_.leftCols(in), a1_.leftCols(map), true);
  conv2_.forward(a1_.leftCols(map), a2_.leftCols(map), true);
  conv3_.forward(a2_.leftCols(map), heat_.leftCols(map));
  softargmax_.forward(heat_.leftCols(map), coords_.leftCols(batch));
  // Pixels to [-1, 1]: u / (W / 2) - 1, v / (H / 2) - 1.
  for (int k = 0; k < config_.points; ++k) {
    features_.row(2 * k).head(batch) =
        coords_.row(2 * k).head(batch).array() * T(2.0 / config_.width) - T(1);
    features_.row(2 * k + 1).head(batch) =
        coords_.row(2 * k + 1).head(batch).array() * T(2.0 / config_.height) - T(1);
  }
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::forward(int batch) {
  encode(batch);
  decoder_.forward(features_.leftCols(batch));
}

template <typename T>
Eigen::Vector2d BasicFeaturePointAutoencoder<T>::point(int b, int k) const {
  return {static_cast<double>(coords_(2 * k, b)), static_cast<double>(coords_(2 * k + 1, b))};
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::backward(int batch, const Matrix& drecon) {
  const Eigen::Index in = conv1_.inPixels() * batch, map = conv1_.outPixels() * batch;
  decoder_.gradOutput(batch) = drecon.leftCols(batch);
  decoder_.backward(batch, true, true);
  const auto dfeat = decoder_.inputGrad(batch);
  for (int k = 0; k < config_.points; ++k) {
    d_coords_.row(2 * k).head(batch) = dfeat.row(2 * k) * T(2.0 / config_.width);
    d_coords_.row(2 * k + 1).head(batch) = dfeat.row(2 * k + 1) * T(2.0 / config_.height);
  }
  softargmax_.backward(heat_.leftCols(map), d_coords_.leftCols(batch), d_heat_.leftCols(map));
  const nn::ConstMatRef<T> a2 = a2_.leftCols(map), a1 = a1_.leftCols(map);
  auto da2 = d_a2_.leftCols(map);
  auto da1 = d_a1_.leftCols(map);
  nn::MatRef<T> da2_ref(da2), da1_ref(da1);
  conv3_.backward(a2, d_heat_.leftCols(map), &da2_ref, &a2);
  conv2_.backward(a1, da2, &da1_ref, &a1);
  conv1_.backward(x0_.leftCols(in), da1, nullptr);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::zeroGrad() {
  for (auto* l : {&conv1_, &conv2_, &conv3_}) l->zeroGrad();
  softargmax_.zeroGrad();
  decoder_.zeroGrad();
}

template <typename T>
std::vector<nn::ParamView<T>> BasicFeaturePointAutoencoder<T>::params() {
  std::vector<nn::ParamView<T>> p;
  for (auto* l : {&conv1_, &conv2_, &conv3_}) {
    for (const auto& v : l->params()) p.push_back(v);
  }
  for (const auto& v : softargmax_.params()) p.push_back(v);
  for (const auto& v : decoder_.params()) p.push_back(v);
  return p;
}

template <typename T>
Eigen::Index BasicFeaturePointAutoencoder<T>::numParams() {
  return nn::countParams(params());
}

template <typename T>
double BasicFeaturePointAutoencoder<T>::encoderMacsPerFrame() const {
  return conv1_.macsPerSample() + conv2_.macsPerSample() + conv3_.macsPerSample();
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
  for (const auto* l : {&conv1_, &conv2_, &conv3_}) l->save(w);
  softargmax_.save(w);
  decoder_.save(w);
}

template <typename T>
void BasicFeaturePointAutoencoder<T>::load(nn::BinaryReader& r) {
  r.expectTag("feature_point_autoencoder");
  for (auto* l : {&conv1_, &conv2_, &conv3_}) l->load(r);
  softargmax_.load(r);
  decoder_.load(r);
}

template class BasicFeaturePointAutoencoder<float>;
template class BasicFeaturePointAutoencoder<double>;
template void downsampleFrame<float>(const AutoencoderConfig&, const std::uint8_t*, float*);
template void downsampleFrame<double>(const AutoencoderConfig&, const std::uint8_t*, double*);

namespace {
constexpr ModelFormat kFormat{"autoencoder model", "reach-feature-point-autoencoder", 1};
}  // namespace

void saveAutoencoderModel(const std::string& path, const FeaturePointAutoencoder& model) {
  saveModelFile(path, kFormat, [&](nn::BinaryWriter& w) {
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
  loadModelFile(path, kFormat, [&](nn::BinaryReader& r) {
    AutoencoderConfig c;
    for (int* v : {&c.width, &c.height, &c.channels1, &c.channels2, &c.points, &c.decoder_hidden,
                   &c.downsample}) {
      *v = r.pod<std::int32_t>();
    }
    try {
      model.emplace(c, max_batch);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
    model->load(r);
  });
  return std::move(*model);
}

}  // namespace reach::vision
