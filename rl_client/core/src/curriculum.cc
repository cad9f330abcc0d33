#include "reach/rl/curriculum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace reach::rl {
namespace {

// A success threshold read back from a checkpoint: a distance in metres.
double checkedThreshold(double t) {
  if (!std::isfinite(t) || t <= 0.0 || t > 10.0) {
    throw std::runtime_error("curriculum: threshold " + std::to_string(t) + " m is not one");
  }
  return t;
}

}  // namespace

double ThresholdSteps::lowered(double threshold) const {
  // Small tolerance: 0.11 reached by repeated float subtraction must still count as >= 0.11.
  const double step = threshold >= switch_at - 1e-9 ? large_step : small_step;
  return std::max(floor, threshold - step);
}

ConsecutiveSuccessScheduler::ConsecutiveSuccessScheduler(ThresholdSteps steps, int required)
    : steps_(steps), required_(required), threshold_(steps.start) {}

bool ConsecutiveSuccessScheduler::record(bool success) {
  streak_ = success ? streak_ + 1 : 0;
  if (streak_ < required_ || threshold_ <= steps_.floor + 1e-12) return false;
  streak_ = 0;
  threshold_ = steps_.lowered(threshold_);
  return true;
}

void ConsecutiveSuccessScheduler::save(nn::BinaryWriter& w) const {
  w.tag("consecutive-success-scheduler");
  w.pod(threshold_);
  w.pod(streak_);
}

void ConsecutiveSuccessScheduler::load(nn::BinaryReader& r) {
  r.expectTag("consecutive-success-scheduler");
  threshold_ = checkedThreshold(r.pod<double>());
  streak_ = r.pod<int>();
  if (streak_ < 0) throw std::runtime_error("consecutive-success-scheduler: negative streak");
}

EvaluationScheduler::EvaluationScheduler(ThresholdSteps steps, std::int64_t every_steps,
                                         int episodes, double target_success)
    : steps_(steps),
      every_(every_steps),
      episodes_(episodes),
      target_(target_success),
      threshold_(steps.start) {}

bool EvaluationScheduler::evaluationDue(std::int64_t env_steps) const {
  return env_steps - last_eval_ >= every_;
}

bool EvaluationScheduler::report(std::int64_t env_steps, double success_rate) {
  last_eval_ = env_steps;
  if (success_rate < target_ || threshold_ <= steps_.floor + 1e-12) return false;
  threshold_ = steps_.lowered(threshold_);
  return true;
}

void EvaluationScheduler::save(nn::BinaryWriter& w) const {
  w.tag("evaluation-scheduler");
  w.pod(threshold_);
  w.pod(last_eval_);
}

void EvaluationScheduler::load(nn::BinaryReader& r) {
  r.expectTag("evaluation-scheduler");
  threshold_ = checkedThreshold(r.pod<double>());
  last_eval_ = r.pod<std::int64_t>();
  if (last_eval_ < 0) throw std::runtime_error("evaluation-scheduler: negative step count");
}

}  // namespace reach::rl
