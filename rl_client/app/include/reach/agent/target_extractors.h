#pragma once
// The extractor an image-input evaluation uses, built from what the environment offers
// (background frames, the target's geometry) and, for the CNN, its trained model file.
#include <memory>
#include <string>

#include "reach/agent/env_provider.h"
#include "reach/vision/extraction.h"

namespace reach::agent {

// kind: classical | cnn. Throws std::invalid_argument for another kind or a missing model,
// std::runtime_error when the env has no frames or the model file is unreadable.
std::unique_ptr<vision::TargetExtractor> makeTargetExtractor(const std::string& kind,
                                                             TargetedEnv& env,
                                                             const std::string& cnn_model);

// "classical extraction", "CNN extraction": the paper's words for its image rows.
std::string imageRowLabel(const std::string& kind);

}  // namespace reach::agent
