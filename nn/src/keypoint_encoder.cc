#include "reach/nn/keypoint_encoder.h"

#include <stdexcept>

namespace reach::nn {
namespace {

Conv2dShape shape(int in, int out, int stride, int h, int w) {
  Conv2dShape s;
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
// sharper start than beta = 1: over thousands of cells a flat softmax puts every point at the
// frame's centre, where no gradient tells them apart.
SoftArgmaxOptions gridOptions() {
  SoftArgmaxOptions o;
  o.grid = {0.5, 0.5, 2.0, 2.0};
  o.inverse_temperature = 4.0;
  o.learn_temperature = true;
  return o;
}

const KeypointEncoderConfig& checked(const KeypointEncoderConfig& c) {
  if (c.width < 4 || c.height < 4 || c.width > 4096 || c.height > 4096) {
    throw std::invalid_argument("keypoint encoder: frame size out of range");
  }
  for (int v : {c.channels1, c.channels2, c.points}) {
    if (v < 1 || v > 1024)
      throw std::invalid_argument("keypoint encoder: a layer size out of range");
  }
  return c;
}

}  // namespace

template <typename T>
KeypointEncoder<T>::KeypointEncoder(const KeypointEncoderConfig& c, int max_batch)
    : config_(checked(c)),
      max_batch_(max_batch),
      conv1_(shape(3, c.channels1, 2, c.height, c.width)),
      conv2_(shape(c.channels1, c.channels2, 1, conv1_.shape().outHeight(),
                   conv1_.shape().outWidth())),
      conv3_(
          shape(c.channels2, c.points, 1, conv2_.shape().outHeight(), conv2_.shape().outWidth())),
      softargmax_(c.points, conv3_.shape().outHeight(), conv3_.shape().outWidth(), max_batch,
                  gridOptions()) {
  if (max_batch < 1) throw std::invalid_argument("keypoint encoder: max_batch must be positive");
  const Eigen::Index in = conv1_.inPixels() * max_batch, map = conv1_.outPixels() * max_batch;
  x0_ = Mat<T>::Zero(3, in);
  a1_ = d_a1_ = Mat<T>::Zero(c.channels1, map);
  a2_ = d_a2_ = Mat<T>::Zero(c.channels2, map);
  heat_ = d_heat_ = Mat<T>::Zero(c.points, map);
  coords_ = d_coords_ = features_ = Mat<T>::Zero(2 * c.points, max_batch);
}

template <typename T>
void KeypointEncoder<T>::init(Rng& rng) {
  conv1_.init(Init::kHe, rng);
  conv2_.init(Init::kHe, rng);
  conv3_.init(Init::kXavier, rng);
}

template <typename T>
void KeypointEncoder<T>::setInput(int b, const std::uint8_t* rgb) {
  if (b < 0 || b >= max_batch_)
    throw std::out_of_range("keypoint encoder: sample beyond max_batch");
  const Eigen::Index n = conv1_.inPixels() * 3;
  T* dst = x0_.data() + b * n;
  for (Eigen::Index i = 0; i < n; ++i) dst[i] = static_cast<T>(rgb[i]) / T(255) - T(0.5);
}

template <typename T>
void KeypointEncoder<T>::forward(int batch) {
  if (batch < 1 || batch > max_batch_) throw std::out_of_range("keypoint encoder: batch");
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
void KeypointEncoder<T>::backward(int batch, const ConstMatRef<T>& dfeat) {
  const Eigen::Index in = conv1_.inPixels() * batch, map = conv1_.outPixels() * batch;
  for (int k = 0; k < config_.points; ++k) {
    d_coords_.row(2 * k).head(batch) = dfeat.row(2 * k).head(batch) * T(2.0 / config_.width);
    d_coords_.row(2 * k + 1).head(batch) =
        dfeat.row(2 * k + 1).head(batch) * T(2.0 / config_.height);
  }
  softargmax_.backward(heat_.leftCols(map), d_coords_.leftCols(batch), d_heat_.leftCols(map));
  const ConstMatRef<T> a2 = a2_.leftCols(map), a1 = a1_.leftCols(map);
  auto da2 = d_a2_.leftCols(map);
  auto da1 = d_a1_.leftCols(map);
  MatRef<T> da2_ref(da2), da1_ref(da1);
  conv3_.backward(a2, d_heat_.leftCols(map), &da2_ref, &a2);
  conv2_.backward(a1, da2, &da1_ref, &a1);
  conv1_.backward(x0_.leftCols(in), da1, nullptr);
}

template <typename T>
void KeypointEncoder<T>::zeroGrad() {
  for (auto* l : {&conv1_, &conv2_, &conv3_}) l->zeroGrad();
  softargmax_.zeroGrad();
}

template <typename T>
std::vector<ParamView<T>> KeypointEncoder<T>::params() {
  std::vector<ParamView<T>> p;
  for (auto* l : {&conv1_, &conv2_, &conv3_}) {
    for (const auto& v : l->params()) p.push_back(v);
  }
  for (const auto& v : softargmax_.params()) p.push_back(v);
  return p;
}

template <typename T>
double KeypointEncoder<T>::macsPerFrame() const {
  return conv1_.macsPerSample() + conv2_.macsPerSample() + conv3_.macsPerSample();
}

template <typename T>
void KeypointEncoder<T>::save(BinaryWriter& w) const {
  w.tag("keypoint_encoder");
  for (int v :
       {config_.width, config_.height, config_.channels1, config_.channels2, config_.points}) {
    w.pod(static_cast<std::int32_t>(v));
  }
  for (const auto* l : {&conv1_, &conv2_, &conv3_}) l->save(w);
  softargmax_.save(w);
}

template <typename T>
void KeypointEncoder<T>::load(BinaryReader& r) {
  r.expectTag("keypoint_encoder");
  for (int v :
       {config_.width, config_.height, config_.channels1, config_.channels2, config_.points}) {
    if (r.pod<std::int32_t>() != v) throw std::runtime_error("keypoint encoder: other sizes");
  }
  for (auto* l : {&conv1_, &conv2_, &conv3_}) l->load(r);
  softargmax_.load(r);
}

template class KeypointEncoder<float>;
template class KeypointEncoder<double>;

}  // namespace reach::nn
