#pragma once
// Threshold curricula of the paper. ConsecutiveSuccessScheduler (the SB3 runs): after N
// successes in a row lower the threshold by a large step while at or above a switch value, by
// a small step below it, never under the floor. EvaluationScheduler (the custom TD3): every K
// steps ask for M noise-free episodes and lower the threshold when the success rate reaches
// the target rate. Both only decide; the caller applies the threshold to env and agent.
#include <cstdint>

#include "reach/nn/binary_io.h"

namespace reach::rl {

struct ThresholdSteps {
  double start = 0.20;
  double floor = 0.02;
  double large_step = 0.02;
  double small_step = 0.01;
  double switch_at = 0.11;  // large steps while threshold >= switch_at
  // Next threshold after one lowering.
  double lowered(double threshold) const;
};

class ConsecutiveSuccessScheduler {
 public:
  explicit ConsecutiveSuccessScheduler(ThresholdSteps steps = {}, int required = 15);
  // Records one finished training episode; true when the threshold was lowered.
  bool record(bool success);
  double threshold() const { return threshold_; }
  int streak() const { return streak_; }
  void save(nn::BinaryWriter& w) const;
  void load(nn::BinaryReader& r);

 private:
  ThresholdSteps steps_;
  int required_;
  double threshold_;
  int streak_ = 0;
};

class EvaluationScheduler {
 public:
  EvaluationScheduler(ThresholdSteps steps = {}, std::int64_t every_steps = 1000,
                      int episodes = 100, double target_success = 0.95);
  // True when an evaluation is due at this env step count (then call report()).
  bool evaluationDue(std::int64_t env_steps) const;
  // Result of the evaluation made at env_steps; true when the threshold was lowered.
  bool report(std::int64_t env_steps, double success_rate);
  double threshold() const { return threshold_; }
  int episodes() const { return episodes_; }
  void save(nn::BinaryWriter& w) const;
  void load(nn::BinaryReader& r);

 private:
  ThresholdSteps steps_;
  std::int64_t every_;
  int episodes_;
  double target_;
  double threshold_;
  std::int64_t last_eval_ = 0;
};

}  // namespace reach::rl
