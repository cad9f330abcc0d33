#include "reach/vision/cnn_training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "data_parallel.h"
#include "reach/common/rng.h"
#include "reach/nn/adam.h"

namespace reach::vision {
namespace {

// Loss weights, all in units of squared pixels of the centre's image: an error of 1 cm in
// height moves the estimate by about 0.3 px at the table's edge (0.5 m off the optical axis,
// 1.9 m below the camera, 7.7 mm per pixel), and the visible share's log loss gets a weight
// that keeps it from dominating once the position is learnt.
constexpr double kHuberPixels = 1.0;
constexpr double kHeightPixelsPerMetre = 35.0;
constexpr double kVisibleWeight = 0.5;

struct Losses {
  double total = 0.0, pixel_error = 0.0;
  int positioned = 0;
  Losses& operator+=(const Losses& o) {
    total += o.total;
    pixel_error += o.pixel_error;
    positioned += o.positioned;
    return *this;
  }
};

// One replica's loss gradients on the n samples at `samples`.
Losses lossGradients(const TrainingSet& data, const std::size_t* samples, int n, int full_batch,
                     CnnLocator& net, nn::MatR& duv, nn::MatR& dz, nn::MatR& dv) {
  for (int b = 0; b < n; ++b) net.setInput(b, data.frame(samples[b]));
  net.forward(n);
  Losses l;
  const double scale = 1.0 / full_batch;
  for (int b = 0; b < n; ++b) {
    const TrainingSet::Label& y = data.labels[samples[b]];
    duv.col(b).setZero();
    dz(0, b) = 0;
    if (y.has_position) {
      const Eigen::Vector2d e = net.pixel(b) - y.uv;
      const double r = e.norm();
      l.total += r <= kHuberPixels ? 0.5 * r * r : kHuberPixels * (r - 0.5 * kHuberPixels);
      const Eigen::Vector2d g = r <= kHuberPixels ? e : kHuberPixels * e / r;
      duv.col(b) = (scale * g).cast<float>();
      const double ez = kHeightPixelsPerMetre * (net.z(b) - y.z);
      l.total += 0.5 * ez * ez;
      dz(0, b) = static_cast<float>(scale * kHeightPixelsPerMetre * ez);
      l.pixel_error += r;
      ++l.positioned;
    }
    const double p = net.visible(b);
    const double t = std::clamp(y.visible, 0.0, 1.0);
    l.total -= kVisibleWeight *
               (t * std::log(std::max(p, 1e-12)) + (1 - t) * std::log(std::max(1 - p, 1e-12)));
    dv(0, b) = static_cast<float>(scale * kVisibleWeight * (p - t));
  }
  net.backward(n, duv, dz, dv);
  return l;
}

}  // namespace

void TrainingSet::add(const Dataset& data, std::size_t limit, double min_visible) {
  const CameraView& view = data.info().view;
  if (width == 0) {
    width = view.width;
    height = view.height;
  } else if (view.width != width || view.height != height) {
    throw std::invalid_argument(data.dir() + ": frames of another size than the training set's");
  }
  const std::size_t n = limit ? std::min(limit, data.size()) : data.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Frame f = data.frame(i);
    const FrameLabel& fl = data.labels()[i];
    Label l;
    l.z = fl.target.z();
    l.visible = std::clamp(fl.visible_fraction, 0.0, 1.0);
    const auto uv = view.project(fl.target);
    // A cylinder knocked off the table, or out of the picture, teaches "nothing here".
    const bool in_view = uv && uv->x() >= 0 && uv->y() >= 0 && uv->x() <= width &&
                         uv->y() <= height &&
                         std::abs(fl.target.z() - data.info().geometry.table_z) < 0.2;
    if (!in_view) l.visible = 0.0;
    l.has_position = in_view && l.visible >= min_visible;
    if (uv) l.uv = *uv;
    pixels.insert(pixels.end(), f.rgb.begin(), f.rgb.end());
    labels.push_back(l);
  }
}

void TrainingSet::addBackgrounds(const Dataset& data) {
  for (const auto& file : data.backgroundFiles()) {
    const Frame f = data.loadFrame(file);
    if (width == 0) {
      width = f.view.width;
      height = f.view.height;
    }
    pixels.insert(pixels.end(), f.rgb.begin(), f.rgb.end());
    labels.push_back(Label{});
  }
}

CnnLocator trainCnn(const TrainingSet& data, const CnnTrainOptions& o,
                    const std::function<void(const EpochLog&)>& progress) {
  if (data.size() == 0) throw std::invalid_argument("trainCnn: no training frames");
  if (o.epochs < 1 || o.batch < 1 || o.threads < 1 || o.threads > 16) {
    throw std::invalid_argument("trainCnn: epochs, batch and threads (1..16) must be positive");
  }
  CnnConfig net_config = o.network;
  net_config.width = data.width;
  net_config.height = data.height;
  Rng rng(o.seed);
  std::vector<CnnLocator> replicas = makeReplicas<CnnLocator>(net_config, o.batch, o.threads, rng);
  const int threads = static_cast<int>(replicas.size());
  const int per_thread = samplesPerThread(o.batch, o.threads);
  nn::Adam<float> adam(replicas[0].params(), {o.learning_rate, 0.9, 0.999, 1e-8});
  // Each replica's gradient buffers, found by its address.
  const auto index = [&](const CnnLocator& net) { return &net - replicas.data(); };
  std::vector<nn::MatR> duv(threads, nn::MatR::Zero(2, per_thread));
  std::vector<nn::MatR> dz(threads, nn::MatR::Zero(1, per_thread));
  std::vector<nn::MatR> dv(threads, nn::MatR::Zero(1, per_thread));
  const auto t0 = std::chrono::steady_clock::now();
  trainDataParallel<Losses>(
      replicas, adam, data.size(), {o.epochs, o.batch, o.learning_rate, o.final_learning_rate}, rng,
      [&](CnnLocator& net, const std::size_t* samples, int n, int full_batch) {
        const auto t = index(net);
        return lossGradients(data, samples, n, full_batch, net, duv[t], dz[t], dv[t]);
      },
      [&](int epoch, const Losses& sum) {
        if (!progress) return;
        EpochLog log;
        log.epoch = epoch;
        log.loss = sum.total / static_cast<double>(data.size());
        log.pixel_error = sum.positioned ? sum.pixel_error / sum.positioned : 0.0;
        log.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        progress(log);
      });
  // The trained parameters in a locator for one frame at a time.
  CnnLocator out(net_config, 1);
  out.copyParamsFrom(replicas[0]);
  return out;
}

}  // namespace reach::vision
