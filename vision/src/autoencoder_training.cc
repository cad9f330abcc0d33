#include "reach/vision/autoencoder_training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "data_parallel.h"
#include "reach/common/rng.h"
#include "reach/nn/adam.h"

namespace reach::vision {
namespace {

constexpr std::size_t kMedianFrames = 501;

struct Losses {
  double total = 0.0, foreground_sq = 0.0, erased_sq = 0.0;
  std::size_t foreground = 0;
  Losses& operator+=(const Losses& o) {
    total += o.total;
    foreground_sq += o.foreground_sq;
    erased_sq += o.erased_sq;
    foreground += o.foreground;
    return *this;
  }
};

// Sample b's weighted squared error (its gradient into drecon when given) and the
// foreground's plain squared errors, of the model and of the background.
template <typename Recon>
Losses sampleLoss(const ReconstructionTargets& t, std::size_t frame, const Recon& recon,
                  double foreground_weight, double scale, nn::MatR* drecon, int b) {
  Losses l;
  const float* y = t.target(frame);
  const std::uint8_t* mask = t.mask(frame);
  const int pixels = t.recon_size / 3;
  for (int p = 0; p < pixels; ++p) {
    const double w = mask[p] ? 1.0 + foreground_weight : 1.0;
    for (int c = 0; c < 3; ++c) {
      const int i = 3 * p + c;
      const double e = static_cast<double>(recon(i)) - y[i];
      l.total += w * e * e;
      if (drecon) (*drecon)(i, b) = static_cast<float>(2.0 * w * e * scale);
      if (mask[p]) {
        l.foreground_sq += e * e;
        const double eb = static_cast<double>(t.background[i]) - y[i];
        l.erased_sq += eb * eb;
      }
    }
    if (mask[p]) ++l.foreground;
  }
  l.total /= t.recon_size;
  return l;
}

double rms(double sum_sq, std::size_t pixels) {
  return pixels ? std::sqrt(sum_sq / (3.0 * static_cast<double>(pixels))) : 0.0;
}

}  // namespace

void FrameSet::add(const Dataset& data, std::size_t limit) {
  const std::size_t n = limit ? std::min(limit, data.size()) : data.size();
  for (std::size_t i = 0; i < n; ++i) add(data.frame(i));
}

void FrameSet::add(const Frame& f) {
  if (count == 0) {
    width = f.view.width;
    height = f.view.height;
  } else if (f.view.width != width || f.view.height != height) {
    throw std::invalid_argument("frames of " + std::to_string(f.view.width) + "x" +
                                std::to_string(f.view.height) + " in a set of " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  pixels.insert(pixels.end(), f.rgb.begin(), f.rgb.end());
  ++count;
}

ReconstructionTargets::ReconstructionTargets(const FrameSet& frames, const AutoencoderConfig& c,
                                             double foreground_threshold) {
  recon_size = (c.width / c.downsample) * (c.height / c.downsample) * 3;
  const std::size_t n = frames.size();
  targets.resize(n * recon_size);
  for (std::size_t i = 0; i < n; ++i) {
    downsampleFrame(c, frames.frame(i), targets.data() + i * recon_size);
  }
  // The median of frames spread over the set: wherever the cylinder is, most frames show
  // the scene without it there.
  const std::size_t m = std::min(n, kMedianFrames);
  background.resize(recon_size);
  std::vector<float> column(m);
  for (int k = 0; k < recon_size; ++k) {
    for (std::size_t j = 0; j < m; ++j) column[j] = targets[(j * n / m) * recon_size + k];
    std::nth_element(column.begin(), column.begin() + m / 2, column.end());
    background[k] = column[m / 2];
  }
  const int pixels = recon_size / 3;
  foreground.resize(n * pixels);
  for (std::size_t i = 0; i < n; ++i) {
    const float* y = target(i);
    for (int p = 0; p < pixels; ++p) {
      float d = 0;
      for (int ch = 0; ch < 3; ++ch)
        d = std::max(d, std::abs(y[3 * p + ch] - background[3 * p + ch]));
      foreground[i * pixels + p] = d > foreground_threshold ? 1 : 0;
    }
  }
}

FeaturePointAutoencoder trainAutoencoder(
    const FrameSet& frames, const AutoencoderTrainOptions& o,
    const std::function<void(const AutoencoderEpochLog&)>& progress) {
  if (frames.size() == 0) throw std::invalid_argument("trainAutoencoder: no training frames");
  if (o.epochs < 1 || o.batch < 1 || o.threads < 1 || o.threads > 16) {
    throw std::invalid_argument(
        "trainAutoencoder: epochs, batch and threads (1..16) must be positive");
  }
  AutoencoderConfig net_config = o.network;
  net_config.width = frames.width;
  net_config.height = frames.height;
  const ReconstructionTargets targets(frames, net_config, o.foreground_threshold);
  Rng rng(o.seed);
  std::vector<FeaturePointAutoencoder> replicas =
      makeReplicas<FeaturePointAutoencoder>(net_config, o.batch, o.threads, rng);
  const int threads = static_cast<int>(replicas.size());
  const int per_thread = samplesPerThread(o.batch, o.threads);
  nn::Adam<float> adam(replicas[0].params(), {o.learning_rate, 0.9, 0.999, 1e-8});
  std::vector<nn::MatR> drecon(threads, nn::MatR::Zero(replicas[0].reconSize(), per_thread));
  const auto t0 = std::chrono::steady_clock::now();
  trainDataParallel<Losses>(
      replicas, adam, frames.size(), {o.epochs, o.batch, o.learning_rate, o.final_learning_rate},
      rng,
      [&](FeaturePointAutoencoder& net, const std::size_t* samples, int n, int full_batch) {
        nn::MatR& d = drecon[&net - replicas.data()];
        for (int b = 0; b < n; ++b) net.setInput(b, frames.frame(samples[b]));
        net.forward(n);
        const auto recon = net.reconstruction(n);
        Losses l;
        const double scale = 1.0 / (static_cast<double>(full_batch) * targets.recon_size);
        for (int b = 0; b < n; ++b) {
          l += sampleLoss(targets, samples[b], recon.col(b), o.foreground_weight, scale, &d, b);
        }
        net.backward(n, d);
        return l;
      },
      [&](int epoch, const Losses& sum) {
        if (!progress) return;
        AutoencoderEpochLog log;
        log.epoch = epoch;
        log.loss = sum.total / static_cast<double>(frames.size());
        log.foreground_rms = rms(sum.foreground_sq, sum.foreground);
        log.erased_rms = rms(sum.erased_sq, sum.foreground);
        log.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        progress(log);
      });
  FeaturePointAutoencoder out(net_config, 1);
  out.copyParamsFrom(replicas[0]);
  return out;
}

ReconstructionReport evaluateReconstruction(FeaturePointAutoencoder& model, const FrameSet& frames,
                                            double foreground_threshold) {
  if (frames.size() == 0) throw std::invalid_argument("evaluateReconstruction: no frames");
  const ReconstructionTargets targets(frames, model.config(), foreground_threshold);
  ReconstructionReport r;
  r.frames = frames.size();
  Losses sum;
  double background_sq = 0;
  std::size_t background_pixels = 0, kept = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    model.setInput(0, frames.frame(i));
    model.forward(1);
    const auto recon = model.reconstruction(1).col(0);
    const Losses l = sampleLoss(targets, i, recon, 0.0, 0.0, nullptr, 0);
    sum += l;
    if (l.foreground > 0 && l.foreground_sq < l.erased_sq) ++kept;
    const float* y = targets.target(i);
    const std::uint8_t* mask = targets.mask(i);
    for (int p = 0; p < targets.recon_size / 3; ++p) {
      if (mask[p]) continue;
      for (int c = 0; c < 3; ++c) {
        const double e = static_cast<double>(recon(3 * p + c)) - y[3 * p + c];
        background_sq += e * e;
      }
      ++background_pixels;
    }
  }
  r.foreground_rms = rms(sum.foreground_sq, sum.foreground);
  r.erased_rms = rms(sum.erased_sq, sum.foreground);
  r.background_rms = rms(background_sq, background_pixels);
  r.kept_share = static_cast<double>(kept) / static_cast<double>(frames.size());
  return r;
}

}  // namespace reach::vision
