#include "reach/agent/target_extractors.h"

#include <stdexcept>

#include "reach/vision/classical_extractor.h"
#include "reach/vision/cnn_extractor.h"

namespace reach::agent {
namespace {

// The paper's background: the mean of frames without the target (identical here, as the
// scene is static; a few keep the mean meaningful for a noisy camera).
constexpr int kBackgroundFrames = 4;

}  // namespace

std::unique_ptr<vision::TargetExtractor> makeTargetExtractor(const std::string& kind,
                                                             TargetedEnv& env,
                                                             const std::string& cnn_model) {
  if (!env.frame || !env.background || !env.geometry) {
    throw std::runtime_error("the environment gives no camera frames to take the target from");
  }
  if (kind == "classical") {
    vision::BackgroundModel bg;
    for (int i = 0; i < kBackgroundFrames; ++i) bg.add(env.background());
    return std::make_unique<vision::ClassicalExtractor>(std::move(bg), *env.geometry);
  }
  if (kind == "cnn") {
    if (cnn_model.empty()) {
      throw std::invalid_argument(
          "--target-from cnn needs --cnn-model FILE (reach-vision train-cnn)");
    }
    return std::make_unique<vision::CnnExtractor>(vision::loadCnnModel(cnn_model), *env.geometry);
  }
  throw std::invalid_argument("unknown target source '" + kind + "'; use truth, classical or cnn");
}

std::string imageRowLabel(const std::string& kind) {
  return kind == "cnn" ? "CNN extraction" : kind + " extraction";
}

}  // namespace reach::agent
