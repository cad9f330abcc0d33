#pragma once
// A latent run's autoencoder (observation.source latent): trained once per run, before the
// agent, on top-view frames recorded from the run's own servers, with no labels, and kept
// in the run folder so that a resume and an evaluation see the same encoder.
#include <cstdio>
#include <string>

#include "reach/agent/env_provider.h"
#include "reach/agent/experiment_config.h"

namespace reach::agent {

// RUN_DIR/autoencoder.bin.
std::string latentModelOf(const std::string& run_dir);

// The run's model file, trained first when the run has none (progress lines to log when
// given). Every random draw (frames' targets, network, batches) flows from c.seed.
std::string prepareLatentModel(const ExperimentConfig& c, EnvProvider& envs,
                               const std::string& run_dir, std::FILE* log);

}  // namespace reach::agent
