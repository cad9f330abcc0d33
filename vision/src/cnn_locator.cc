#include "reach/vision/cnn_locator.h"

#include <cmath>
#include <stdexcept>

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

// The stride-2 map's cell (i, j) is centred on input pixel (2i, 2j): centre 2j + 0.5.
nn::SoftArgmaxOptions gridOptions() {
  nn::SoftArgmaxOptions o;
  o.grid = {0.5, 0.5, 2.0, 2.0};
  o.learn_temperature = true;
  return o;
}

}  // namespace

template <typename T>
BasicCnnLocator<T>::BasicCnnLocator(const CnnConfig& c, int max_batch)
    : config_(c),
      max_batch_(max_batch),
      conv1_(shape(3, c.channels1, 3, 2, 1, c.height, c.width)),
      conv2_(shape(c.channels1, c.channels2, 3, 1, 1, conv1_.shape().outHeight(),
                   conv1_.shape().outWidth())),
      conv3_(shape(c.channels2, c.channels3, 3, 1, 1, conv2_.shape().outHeight(),
                   conv2_.shape().outWidth())),
      heat_(shape(c.channels3, 1, 1, 1, 0, conv3_.shape().outHeight(), conv3_.shape().outWidth())),
      heads_{nn::Conv2d<T>(heat_.shape()), nn::Conv2d<T>(heat_.shape())},
      softargmax_(1, conv3_.shape().outHeight(), conv3_.shape().outWidth(), max_batch,
                  gridOptions()) {
  if (c.width < 8 || c.height < 8) throw std::invalid_argument("CnnLocator: frames too small");
  const Eigen::Index in = conv1_.inPixels() * max_batch, first = conv1_.outPixels() * max_batch;
  const Eigen::Index map = conv3_.outPixels() * max_batch;
  x0_ = Matrix::Zero(3, in);
  a1_ = Matrix::Zero(c.channels1, first);
  a2_ = Matrix::Zero(c.channels2, map);
  a3_ = Matrix::Zero(c.channels3, map);
  heat_map_ = d_heat_ = Matrix::Zero(1, map);
  for (int h = 0; h < kReadouts; ++h) maps_[h] = d_maps_[h] = Matrix::Zero(1, map);
  d_a3_ = d_a3_part_ = Matrix::Zero(c.channels3, map);
  d_a2_ = Matrix::Zero(c.channels2, map);
  d_a1_ = Matrix::Zero(c.channels1, first);
  uv_ = Matrix::Zero(2, max_batch);
  readouts_ = Matrix::Zero(kReadouts, max_batch);
}

template <typename T>
void BasicCnnLocator<T>::init(Rng& rng) {
  for (auto* l : {&conv1_, &conv2_, &conv3_}) l->init(nn::Init::kHe, rng);
  heat_.init(nn::Init::kXavier, rng);
  for (auto& h : heads_) h.init(nn::Init::kXavier, rng);
}

template <typename T>
void BasicCnnLocator<T>::setInput(int b, const std::uint8_t* rgb) {
  if (b < 0 || b >= max_batch_) throw std::out_of_range("CnnLocator: sample beyond max_batch");
  const Eigen::Index n = conv1_.inPixels() * 3;
  T* dst = x0_.data() + b * n;
  // Centred on mid-grey: the table, arm and cylinder all lie within [-0.5, 0.5].
  for (Eigen::Index i = 0; i < n; ++i) dst[i] = static_cast<T>(rgb[i]) / T(255) - T(0.5);
}

template <typename T>
void BasicCnnLocator<T>::forward(int batch) {
  if (batch < 1 || batch > max_batch_) throw std::out_of_range("CnnLocator: batch");
  const Eigen::Index in = conv1_.inPixels() * batch, first = conv1_.outPixels() * batch;
  const Eigen::Index map = conv3_.outPixels() * batch;
  conv1_.forward(x0_.leftCols(in), a1_.leftCols(first), true);
  conv2_.forward(a1_.leftCols(first), a2_.leftCols(map), true);
  conv3_.forward(a2_.leftCols(map), a3_.leftCols(map), true);
  heat_.forward(a3_.leftCols(map), heat_map_.leftCols(map));
  softargmax_.forward(heat_map_.leftCols(map), uv_.leftCols(batch));
  for (int h = 0; h < kReadouts; ++h) {
    heads_[h].forward(a3_.leftCols(map), maps_[h].leftCols(map));
    softargmax_.readout(maps_[h].leftCols(map), readouts_.middleRows(h, 1).leftCols(batch));
  }
}

template <typename T>
double BasicCnnLocator<T>::visible(int b) const {
  return 1.0 / (1.0 + std::exp(-visibleLogit(b)));
}

template <typename T>
double BasicCnnLocator<T>::spread(int b) const {
  const int w = conv3_.shape().outWidth();
  const Eigen::Index pixels = conv3_.outPixels();
  const auto a = softargmax_.attention(b + 1).middleCols(b * pixels, pixels);
  const double mu = uv_(0, b), mv = uv_(1, b);
  double s = 0;
  for (Eigen::Index p = 0; p < pixels; ++p) {
    const double du = 0.5 + 2.0 * static_cast<double>(p % w) - mu;
    const double dv = 0.5 + 2.0 * static_cast<double>(p / w) - mv;
    s += a(0, p) * (du * du + dv * dv);
  }
  return std::sqrt(s);
}

template <typename T>
void BasicCnnLocator<T>::backward(int batch, const Matrix& duv, const Matrix& dz,
                                  const Matrix& dvis_logit) {
  const Eigen::Index in = conv1_.inPixels() * batch, first = conv1_.outPixels() * batch;
  const Eigen::Index map = conv3_.outPixels() * batch;
  Matrix dr(kReadouts, batch);
  dr.row(kHeight) = static_cast<T>(config_.z_scale) * dz.leftCols(batch);
  dr.row(kVisible) = dvis_logit.leftCols(batch);
  // The heads all read the same features: their input gradients add up.
  const nn::ConstMatRef<T> a3 = a3_.leftCols(map);
  auto da3 = d_a3_.leftCols(map);
  auto part = d_a3_part_.leftCols(map);
  nn::MatRef<T> da3_ref(da3), part_ref(part);
  for (int h = 0; h < kReadouts; ++h) {
    auto dm = d_maps_[h].leftCols(map);
    nn::MatRef<T> dm_ref(dm);
    softargmax_.readoutBackward(maps_[h].leftCols(map), dr.row(h), &dm_ref);
    heads_[h].backward(a3, dm, h == 0 ? &da3_ref : &part_ref, &a3);
    if (h > 0) da3 += part;
  }
  softargmax_.backward(heat_map_.leftCols(map), duv.leftCols(batch), d_heat_.leftCols(map));
  heat_.backward(a3, d_heat_.leftCols(map), &part_ref, &a3);
  da3 += part;
  const nn::ConstMatRef<T> a2 = a2_.leftCols(map), a1 = a1_.leftCols(first);
  auto da2 = d_a2_.leftCols(map);
  auto da1 = d_a1_.leftCols(first);
  nn::MatRef<T> da2_ref(da2), da1_ref(da1);
  conv3_.backward(a2, da3, &da2_ref, &a2);
  conv2_.backward(a1, da2, &da1_ref, &a1);
  conv1_.backward(x0_.leftCols(in), da1, nullptr);
}

template <typename T>
void BasicCnnLocator<T>::zeroGrad() {
  for (auto* l : {&conv1_, &conv2_, &conv3_, &heat_}) l->zeroGrad();
  for (auto& h : heads_) h.zeroGrad();
  softargmax_.zeroGrad();
}

template <typename T>
std::vector<nn::ParamView<T>> BasicCnnLocator<T>::params() {
  std::vector<nn::ParamView<T>> p;
  for (auto* l : {&conv1_, &conv2_, &conv3_, &heat_}) {
    for (const auto& v : l->params()) p.push_back(v);
  }
  for (auto& h : heads_) {
    for (const auto& v : h.params()) p.push_back(v);
  }
  for (const auto& v : softargmax_.params()) p.push_back(v);
  return p;
}

template <typename T>
Eigen::Index BasicCnnLocator<T>::numParams() {
  return nn::countParams(params());
}

template <typename T>
double BasicCnnLocator<T>::macsPerFrame() const {
  double m = 0;
  for (const auto* l : {&conv1_, &conv2_, &conv3_, &heat_}) m += l->macsPerSample();
  for (const auto& h : heads_) m += h.macsPerSample();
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
  for (int v :
       {config_.width, config_.height, config_.channels1, config_.channels2, config_.channels3}) {
    w.pod(static_cast<std::int32_t>(v));
  }
  w.pod(config_.z_reference);
  w.pod(config_.z_scale);
  for (const auto* l : {&conv1_, &conv2_, &conv3_, &heat_}) l->save(w);
  for (const auto& h : heads_) h.save(w);
  softargmax_.save(w);
}

template <typename T>
void BasicCnnLocator<T>::load(nn::BinaryReader& r) {
  r.expectTag("cnn_locator");
  for (int v :
       {config_.width, config_.height, config_.channels1, config_.channels2, config_.channels3}) {
    if (r.pod<std::int32_t>() != v) {
      throw std::runtime_error("the model's network has other sizes than this locator");
    }
  }
  config_.z_reference = r.pod<double>();
  config_.z_scale = r.pod<double>();
  for (auto* l : {&conv1_, &conv2_, &conv3_, &heat_}) l->load(r);
  for (auto& h : heads_) h.load(r);
  softargmax_.load(r);
}

template class BasicCnnLocator<float>;
template class BasicCnnLocator<double>;

}  // namespace reach::vision
