#include "reach/vision/cnn_training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "data_parallel.h"
#include "reach/common/rng.h"
#include "reach/nn/adam.h"
#include "reach/vision/occlusion_augmenter.h"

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

// What each sample is trained on: its frame, or a share of them with an arm drawn over the
// cylinder, and for a refiner the crop around the cylinder (shifted by up to crop_jitter
// pixels, as the first stage's estimate may be). Each draw comes from the seed, the sample and
// how often it was seen, so the threads' split of a batch does not matter.
class SampleMaker {
 public:
  // visits: one count per sample, shared by the threads' makers.
  SampleMaker(const TrainingSet& data, const CnnTrainOptions& o, std::vector<std::uint32_t>* visits)
      : data_(data),
        options_(o),
        visits_(*visits),
        augmenter_(data.view, data.geometry),
        occluded_(static_cast<std::size_t>(data.width) * data.height * 3),
        crop_(static_cast<std::size_t>(o.crop) * o.crop * 3) {
    for (std::size_t i : data.arm_frames) augmenter_.addArm(data.frame(i));
  }
  // The frame to train on for sample i, and its label in *y.
  const std::uint8_t* frame(std::size_t i, TrainingSet::Label* y) {
    *y = data_.labels[i];
    Rng rng = Rng::derived(options_.seed ^ (0xD1B54A32D192ED03ULL * (i + 1)), visits_[i]++);
    const std::uint8_t* f = occlude(data_.frame(i), y, rng);
    return options_.crop > 0 ? crop(f, y, rng) : f;
  }

 private:
  const std::uint8_t* occlude(const std::uint8_t* f, TrainingSet::Label* y, Rng& rng) {
    if (!y->has_position || y->visible < 0.99) return f;
    const double draw = rng.uniform();
    if (draw >= options_.occlusion + options_.underlay) return f;
    const bool behind = draw >= options_.occlusion;
    const double visible = augmenter_.apply(f, y->pose, rng, occluded_.data(), behind);
    if (visible < 0) return f;
    y->visible = visible;
    y->has_position = visible >= data_.min_visible;
    return occluded_.data();
  }

  const std::uint8_t* crop(const std::uint8_t* f, TrainingSet::Label* y, Rng& rng) {
    const int size = options_.crop, w = data_.width, h = data_.height;
    const int jitter = options_.crop_jitter;
    const auto shift = [&] { return static_cast<int>(rng.below(2 * jitter + 1)) - jitter; };
    // Around the cylinder when it is in the picture, anywhere when it is not.
    const bool in_view = y->visible > 0;
    const int u0 = std::clamp(in_view ? static_cast<int>(std::floor(y->uv.x())) - size / 2 + shift()
                                      : static_cast<int>(rng.below(w - size + 1)),
                              0, w - size);
    const int v0 = std::clamp(in_view ? static_cast<int>(std::floor(y->uv.y())) - size / 2 + shift()
                                      : static_cast<int>(rng.below(h - size + 1)),
                              0, h - size);
    for (int r = 0; r < size; ++r) {
      std::copy_n(f + 3 * ((v0 + r) * w + u0), 3 * size, crop_.data() + 3 * r * size);
    }
    y->uv -= Eigen::Vector2d(u0, v0);
    return crop_.data();
  }

  const TrainingSet& data_;
  const CnnTrainOptions& options_;
  std::vector<std::uint32_t>& visits_;  // a sample is in one thread's share of a batch
  OcclusionAugmenter augmenter_;
  std::vector<std::uint8_t> occluded_, crop_;
};

// One replica's loss gradients on the n samples at `samples`.
Losses lossGradients(const std::size_t* samples, int n, int full_batch, CnnLocator& net,
                     SampleMaker& maker, std::vector<TrainingSet::Label>& ys, nn::MatR& duv,
                     nn::MatR& dz, nn::MatR& dv) {
  for (int b = 0; b < n; ++b) {
    net.setInput(b, maker.frame(samples[b], &ys[b]));
  }
  net.forward(n);
  Losses l;
  const double scale = 1.0 / full_batch;
  for (int b = 0; b < n; ++b) {
    const TrainingSet::Label& y = ys[b];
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
    this->view = view;
    geometry = data.info().geometry;
    this->min_visible = min_visible;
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
    // Through the frame's own camera: under appearance randomisation each frame has its own.
    const auto uv = f.view.project(fl.target);
    // A cylinder knocked off the table, or out of the picture, teaches "nothing here".
    const bool in_view = uv && uv->x() >= 0 && uv->y() >= 0 && uv->x() <= width &&
                         uv->y() <= height &&
                         std::abs(fl.target.z() - data.info().geometry.table_z) < 0.2;
    if (!in_view) l.visible = 0.0;
    l.has_position = in_view && l.visible >= min_visible;
    if (uv) l.uv = *uv;
    l.pose.centre = fl.target;
    l.pose.axis = fl.axis;
    if (fl.arm_moved) arm_frames.push_back(labels.size());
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
  if (!(o.occlusion >= 0 && o.underlay >= 0 && o.occlusion + o.underlay <= 1)) {
    throw std::invalid_argument("trainCnn: occlusion and underlay are shares, together 0..1");
  }
  if (o.crop != 0 && (o.crop < 8 || o.crop > std::min(data.width, data.height) ||
                      o.crop_jitter < 0 || o.crop_jitter > o.crop / 2)) {
    throw std::invalid_argument(
        "trainCnn: a crop of 8 pixels to the frame's size, jitter up to "
        "half the crop");
  }
  CnnConfig net_config = o.network;
  net_config.width = o.crop > 0 ? o.crop : data.width;
  net_config.height = o.crop > 0 ? o.crop : data.height;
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
  std::vector<std::uint32_t> visits(data.size());
  std::vector<SampleMaker> makers;
  for (int t = 0; t < threads; ++t) makers.emplace_back(data, o, &visits);
  std::vector<std::vector<TrainingSet::Label>> ys(threads,
                                                  std::vector<TrainingSet::Label>(per_thread));
  const auto t0 = std::chrono::steady_clock::now();
  trainDataParallel<Losses>(
      replicas, adam, data.size(), {o.epochs, o.batch, o.learning_rate, o.final_learning_rate}, rng,
      [&](CnnLocator& net, const std::size_t* samples, int n, int full_batch) {
        const auto t = index(net);
        return lossGradients(samples, n, full_batch, net, makers[t], ys[t], duv[t], dz[t], dv[t]);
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

CnnCascadeOptions defaultCascade(int epochs, std::uint64_t seed) {
  CnnCascadeOptions c;
  c.locator.epochs = epochs;
  c.locator.seed = seed;
  c.locator.network.strides = {2, 2, 1};
  c.locator.occlusion = 0.3;
  c.locator.underlay = 0.2;
  c.refiner = c.locator;
  c.refiner.epochs = 3 * epochs;
  c.refiner.network.channels = {16, 32, 32, 32};
  c.refiner.network.strides = {1, 2, 1, 1};
  c.refiner.network.head_kernel = 3;
  c.refiner.occlusion = 0.7;
  c.refiner.crop = 40;
  return c;
}

}  // namespace reach::vision
