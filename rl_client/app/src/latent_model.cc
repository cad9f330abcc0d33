#include "reach/agent/latent_model.h"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <vector>

#include "reach/common/rng.h"
#include "reach/vision/autoencoder_training.h"

namespace reach::agent {
namespace {

constexpr std::uint64_t kFrameStream = 13, kAutoencoderStream = 14;

// observation.frames reset frames (arm at its initial pose, targets drawn from the seed).
vision::FrameSet recordFrames(const ExperimentConfig& c, EnvProvider& envs) {
  const std::string space = c.stages.front().action_space;
  Rng rng = Rng::derived(c.seed, kFrameStream);
  EnvRequest r{space, space, std::min(c.num_envs, c.observation.frames), rng.next(), true};
  TargetedEnv env = envs.makeTargetedEnv(c, r);
  if (!env.frame) throw std::runtime_error("observation.source latent: the env gives no frames");
  const int n = env.env->numEnvs();
  rl::GoalObservationBatch obs;
  obs.resize(env.env->spec(), n);
  vision::FrameSet frames;
  while (static_cast<int>(frames.size()) < c.observation.frames) {
    const int k = std::min(n, c.observation.frames - static_cast<int>(frames.size()));
    std::vector<std::uint8_t> mask(n, 0);
    std::vector<std::optional<std::uint64_t>> seeds(n);
    for (int i = 0; i < k; ++i) {
      mask[i] = 1;
      seeds[i] = rng.next();
    }
    env.env->reset(mask, seeds, obs);
    for (int i = 0; i < k; ++i) frames.add(env.frame(i));
  }
  return frames;
}

}  // namespace

std::string latentModelOf(const std::string& run_dir) {
  return (std::filesystem::path(run_dir) / "autoencoder.bin").string();
}

std::string prepareLatentModel(const ExperimentConfig& c, EnvProvider& envs,
                               const std::string& run_dir, std::FILE* log) {
  const std::string path = latentModelOf(run_dir);
  if (std::filesystem::exists(path)) return path;
  const vision::FrameSet frames = recordFrames(c, envs);
  vision::AutoencoderTrainOptions o;
  o.network.points = c.observation.points;
  o.epochs = c.observation.epochs;
  o.foreground_weight = c.observation.foreground_weight;
  o.seed = Rng::derived(c.seed, kAutoencoderStream).next();
  if (log) {
    std::fprintf(log, "reach-agent: training the autoencoder on %zu frames (no labels)\n",
                 frames.size());
  }
  vision::FeaturePointAutoencoder model =
      vision::trainAutoencoder(frames, o, [log](const vision::AutoencoderEpochLog& l) {
        if (!log) return;
        std::fprintf(log,
                     "reach-agent: autoencoder epoch %d  loss %.5f  foreground RMS %.4f (erased "
                     "%.4f)  %.0f s\n",
                     l.epoch, l.loss, l.foreground_rms, l.erased_rms, l.seconds);
      });
  vision::saveAutoencoderModel(path, model);
  return path;
}

}  // namespace reach::agent
