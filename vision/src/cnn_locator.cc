#include "reach/vision/cnn_locator.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "reach/nn/archive_file.h"

namespace reach::vision {
namespace {

nn::Conv2dShape shape(int in, int out, int k, int stride, int pad, int h, int w) {
  nn::Conv2dShape s;
  s.in_channels = in;
  s.out_channels = out;
  s.kernel = k;
  s.stride = stride;
  s.padding = pad;
  s.in_height = h;
  s.in_width = w;
  return s;
}

void check(const CnnConfig& c) {
  if (c.width < 8 || c.height < 8) throw std::invalid_argument("CnnLocator: frames too small");
  if (c.channels.empty() || c.channels.size() != c.strides.size() || c.channels.size() > 8) {
    throw std::invalid_argument("CnnLocator: 1 to 8 convolutions, a stride for each");
  }
  for (std::size_t i = 0; i < c.channels.size(); ++i) {
    if (c.channels[i] < 1 || c.channels[i] > 1024 || (c.strides[i] != 1 && c.strides[i] != 2)) {
      throw std::invalid_argument("CnnLocator: convolution " + std::to_string(i + 1) +
                                  ": channels 1..1024, stride 1 or 2");
    }
  }
  if (c.head_kernel < 1 || c.head_kernel > 15 || c.head_kernel % 2 == 0) {
    throw std::invalid_argument("CnnLocator: the heads' kernel must be odd, 1..15");
  }
}

// What a configuration read from a file would allocate, counted before anything is: the
// convolutions' weights and one frame's activations (the heads counted as the heat map alone,
// a lower bound is enough). check(c) bounds every factor, so no product overflows.
void checkFits(const CnnConfig& c, const nn::BinaryReader& r) {
  std::int64_t weights = 0, activations = std::int64_t{3} * c.width * c.height;
  int in = 3, h = c.height, w = c.width;
  for (std::size_t i = 0; i < c.channels.size(); ++i) {
    const nn::Conv2dShape s = shape(in, c.channels[i], 3, c.strides[i], 1, h, w);
    weights += s.patchSize() * s.out_channels;
    activations += s.outPixels() * s.out_channels;
    in = c.channels[i], h = s.outHeight(), w = s.outWidth();
  }
  weights += shape(in, 1, c.head_kernel, 1, c.head_kernel / 2, h, w).patchSize();
  nn::checkNetworkFits(r, weights, activations);
}

// A padded 3x3 convolution at stride 2 centres its cell j on input cell 2j, so cell j of a map
// at total stride s sits on input pixel s j, whose centre is at s j + 0.5.
nn::SoftArgmaxOptions gridOptions(int stride) {
  nn::SoftArgmaxOptions o;
  o.grid = {0.5, 0.5, static_cast<double>(stride), static_cast<double>(stride)};
  o.learn_temperature = true;
  return o;
}

}  // namespace

int CnnConfig::mapStride() const {
  int s = 1;
  for (int v : strides) s *= v;
  return s;
}

template <typename T>
BasicCnnLocator<T>::BasicCnnLocator(const CnnConfig& c, int max_batch)
    : config_(c), max_batch_(max_batch) {
  check(c);
  int in = 3, h = c.height, w = c.width;
  acts_.push_back(Matrix::Zero(3, Eigen::Index{h} * w * max_batch));
  for (std::size_t i = 0; i < c.channels.size(); ++i) {
    convs_.emplace_back(shape(in, c.channels[i], 3, c.strides[i], 1, h, w));
    in = c.channels[i];
    h = convs_.back().shape().outHeight();
    w = convs_.back().shape().outWidth();
    acts_.push_back(Matrix::Zero(in, convs_.back().outPixels() * max_batch));
  }
  d_acts_.resize(acts_.size());
  for (std::size_t i = 1; i < acts_.size(); ++i)
    d_acts_[i] = Matrix::Zero(acts_[i].rows(), acts_[i].cols());
  heads_ = nn::Conv2d<T>(shape(in, kHeadChannels, c.head_kernel, 1, c.head_kernel / 2, h, w));
  softargmax_ = nn::SpatialSoftArgmax<T>(1, h, w, max_batch, gridOptions(c.mapStride()));
  const Eigen::Index map = heads_.outPixels() * max_batch;
  head_maps_ = d_head_maps_ = Matrix::Zero(kHeadChannels, map);
  heat_map_ = d_heat_ = Matrix::Zero(1, map);
  for (int r = 0; r < kReadouts; ++r) maps_[r] = d_maps_[r] = Matrix::Zero(1, map);
  uv_ = Matrix::Zero(2, max_batch);
  readouts_ = dr_ = Matrix::Zero(kReadouts, max_batch);
}

template <typename T>
void BasicCnnLocator<T>::init(Rng& rng) {
  for (auto& l : convs_) l.init(nn::Init::kHe, rng);
  heads_.init(nn::Init::kXavier, rng);
}

template <typename T>
void BasicCnnLocator<T>::setInput(int b, const std::uint8_t* rgb) {
  if (b < 0 || b >= max_batch_) throw std::out_of_range("CnnLocator: sample beyond max_batch");
  const Eigen::Index n = convs_[0].inPixels() * 3;
  T* dst = acts_[0].data() + b * n;
  // Centred on mid-grey: the table, arm and cylinder all lie within [-0.5, 0.5].
  for (Eigen::Index i = 0; i < n; ++i) dst[i] = static_cast<T>(rgb[i]) / T(255) - T(0.5);
}

template <typename T>
void BasicCnnLocator<T>::forward(int batch) {
  if (batch < 1 || batch > max_batch_) throw std::out_of_range("CnnLocator: batch");
  for (std::size_t i = 0; i < convs_.size(); ++i) {
    convs_[i].forward(acts_[i].leftCols(convs_[i].inPixels() * batch),
                      acts_[i + 1].leftCols(convs_[i].outPixels() * batch), true);
  }
  const Eigen::Index map = heads_.outPixels() * batch;
  heads_.forward(acts_.back().leftCols(map), head_maps_.leftCols(map));
  heat_map_.leftCols(map) = head_maps_.row(kHeat).leftCols(map);
  softargmax_.forward(heat_map_.leftCols(map), uv_.leftCols(batch));
  for (int r = 0; r < kReadouts; ++r) {
    maps_[r].leftCols(map) = head_maps_.row(r).leftCols(map);
    softargmax_.readout(maps_[r].leftCols(map), readouts_.middleRows(r, 1).leftCols(batch));
  }
}

template <typename T>
double BasicCnnLocator<T>::visible(int b) const {
  return 1.0 / (1.0 + std::exp(-visibleLogit(b)));
}

template <typename T>
double BasicCnnLocator<T>::spread(int b) const {
  const int w = heads_.shape().outWidth();
  const double stride = config_.mapStride();
  const Eigen::Index pixels = heads_.outPixels();
  const auto a = softargmax_.attention(b + 1).middleCols(b * pixels, pixels);
  const double mu = uv_(0, b), mv = uv_(1, b);
  double s = 0;
  for (Eigen::Index p = 0; p < pixels; ++p) {
    const double du = 0.5 + stride * static_cast<double>(p % w) - mu;
    const double dv = 0.5 + stride * static_cast<double>(p / w) - mv;
    s += a(0, p) * (du * du + dv * dv);
  }
  return std::sqrt(s);
}

template <typename T>
void BasicCnnLocator<T>::backward(int batch, const Matrix& duv, const Matrix& dz,
                                  const Matrix& dvis_logit) {
  const Eigen::Index map = heads_.outPixels() * batch;
  dr_.row(kHeight).leftCols(batch) = static_cast<T>(config_.z_scale) * dz.leftCols(batch);
  dr_.row(kVisible).leftCols(batch) = dvis_logit.leftCols(batch);
  for (int r = 0; r < kReadouts; ++r) {
    auto dm = d_maps_[r].leftCols(map);
    nn::MatRef<T> dm_ref(dm);
    softargmax_.readoutBackward(maps_[r].leftCols(map), dr_.row(r).leftCols(batch), &dm_ref);
    d_head_maps_.row(r).leftCols(map) = dm;
  }
  softargmax_.backward(heat_map_.leftCols(map), duv.leftCols(batch), d_heat_.leftCols(map));
  d_head_maps_.row(kHeat).leftCols(map) = d_heat_.leftCols(map);
  // Each layer's input gradient, through the ReLU that made its input (none on the frame).
  const auto backwardThrough = [&](nn::Conv2d<T>& layer, std::size_t in, const auto& dy) {
    const Eigen::Index n = layer.inPixels() * batch;
    const nn::ConstMatRef<T> x = acts_[in].leftCols(n);
    if (in == 0) {
      layer.backward(x, dy, nullptr);
      return;
    }
    auto dx = d_acts_[in].leftCols(n);
    nn::MatRef<T> dx_ref(dx);
    layer.backward(x, dy, &dx_ref, &x);
  };
  backwardThrough(heads_, convs_.size(), d_head_maps_.leftCols(map));
  for (std::size_t i = convs_.size(); i-- > 0;) {
    backwardThrough(convs_[i], i, d_acts_[i + 1].leftCols(convs_[i].outPixels() * batch));
  }
}

template <typename T>
void BasicCnnLocator<T>::zeroGrad() {
  for (auto& l : convs_) l.zeroGrad();
  heads_.zeroGrad();
  softargmax_.zeroGrad();
}

template <typename T>
std::vector<nn::ParamView<T>> BasicCnnLocator<T>::params() {
  std::vector<nn::ParamView<T>> p;
  for (auto& l : convs_) {
    for (const auto& v : l.params()) p.push_back(v);
  }
  for (const auto& v : heads_.params()) p.push_back(v);
  for (const auto& v : softargmax_.params()) p.push_back(v);
  return p;
}

template <typename T>
Eigen::Index BasicCnnLocator<T>::numParams() {
  return nn::countParams(params());
}

template <typename T>
double BasicCnnLocator<T>::macsPerFrame() const {
  double m = heads_.macsPerSample();
  for (const auto& l : convs_) m += l.macsPerSample();
  return m;
}

template <typename T>
void BasicCnnLocator<T>::copyParamsFrom(BasicCnnLocator& other) {
  nn::copyParams(other.params(), params());
}

template <typename T>
void BasicCnnLocator<T>::addGradsFrom(BasicCnnLocator& other) {
  nn::addGrads(other.params(), params());
}

template <typename T>
void BasicCnnLocator<T>::save(nn::BinaryWriter& w) const {
  w.tag("cnn_locator");
  writeCnnConfig(w, config_);
  for (const auto& l : convs_) l.save(w);
  heads_.save(w);
  softargmax_.save(w);
}

template <typename T>
void BasicCnnLocator<T>::load(nn::BinaryReader& r) {
  r.expectTag("cnn_locator");
  const CnnConfig c = readCnnConfig(r);
  if (c.width != config_.width || c.height != config_.height || c.channels != config_.channels ||
      c.strides != config_.strides || c.head_kernel != config_.head_kernel) {
    throw std::runtime_error("the model's network has other sizes than this locator");
  }
  config_.z_reference = c.z_reference;
  config_.z_scale = c.z_scale;
  for (auto& l : convs_) l.load(r);
  heads_.load(r);
  softargmax_.load(r);
}

void writeCnnConfig(nn::BinaryWriter& w, const CnnConfig& c) {
  w.pod(static_cast<std::int32_t>(c.width));
  w.pod(static_cast<std::int32_t>(c.height));
  w.pod(static_cast<std::int32_t>(c.channels.size()));
  for (std::size_t i = 0; i < c.channels.size(); ++i) {
    w.pod(static_cast<std::int32_t>(c.channels[i]));
    w.pod(static_cast<std::int32_t>(c.strides[i]));
  }
  w.pod(static_cast<std::int32_t>(c.head_kernel));
  w.pod(c.z_reference);
  w.pod(c.z_scale);
}

CnnConfig readCnnConfig(nn::BinaryReader& r) {
  CnnConfig c;
  c.width = r.pod<std::int32_t>();
  c.height = r.pod<std::int32_t>();
  if (c.width < 8 || c.width > 4096 || c.height < 8 || c.height > 4096) {
    throw std::runtime_error("frame size out of range");
  }
  const auto layers = r.pod<std::int32_t>();
  if (layers < 1 || layers > 8) throw std::runtime_error("convolution count out of range (1..8)");
  c.channels.resize(layers);
  c.strides.resize(layers);
  for (int i = 0; i < layers; ++i) {
    c.channels[i] = r.pod<std::int32_t>();
    c.strides[i] = r.pod<std::int32_t>();
  }
  c.head_kernel = r.pod<std::int32_t>();
  c.z_reference = r.pod<double>();
  c.z_scale = r.pod<double>();
  try {
    check(c);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  if (!std::isfinite(c.z_reference) || !std::isfinite(c.z_scale)) {
    throw std::runtime_error("height readout z_reference " + std::to_string(c.z_reference) +
                             ", z_scale " + std::to_string(c.z_scale) + " (both must be finite)");
  }
  checkFits(c, r);
  return c;
}

template class BasicCnnLocator<float>;
template class BasicCnnLocator<double>;

}  // namespace reach::vision
