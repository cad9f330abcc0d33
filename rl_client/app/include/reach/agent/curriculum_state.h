#pragma once
// The experiment's threshold curriculum (none, consecutive successes or evaluations) behind
// one interface, so the training callback and the checkpoint need not know which it is.
#include <cstdint>
#include <optional>

#include "reach/agent/experiment_config.h"
#include "reach/nn/binary_io.h"
#include "reach/rl/curriculum.h"

namespace reach::agent {

class Curriculum {
 public:
  explicit Curriculum(const CurriculumSettings& s);
  double threshold() const;
  CurriculumType type() const { return type_; }
  // A finished training episode; true when the threshold was lowered.
  bool recordEpisode(bool success);
  bool evaluationDue(std::int64_t env_steps) const;
  int evaluationEpisodes() const;
  // The success rate of the evaluation made at env_steps; true when lowered.
  bool reportEvaluation(std::int64_t env_steps, double success_rate);
  void save(nn::BinaryWriter& w) const;
  void load(nn::BinaryReader& r);

 private:
  CurriculumType type_;
  double fixed_;
  std::optional<rl::ConsecutiveSuccessScheduler> consecutive_;
  std::optional<rl::EvaluationScheduler> evaluation_;
};

}  // namespace reach::agent
