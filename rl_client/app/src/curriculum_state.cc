#include "reach/agent/curriculum_state.h"

namespace reach::agent {
namespace {

rl::ThresholdSteps stepsOf(const CurriculumSettings& s) {
  return rl::ThresholdSteps{s.start, s.floor, s.large_step, s.small_step, s.switch_at};
}

}  // namespace

Curriculum::Curriculum(const CurriculumSettings& s) : type_(s.type), fixed_(s.start) {
  if (type_ == CurriculumType::kConsecutive) consecutive_.emplace(stepsOf(s), s.count);
  if (type_ == CurriculumType::kEvaluation) {
    evaluation_.emplace(stepsOf(s), s.every_steps, s.episodes, s.success_rate);
  }
}

double Curriculum::threshold() const {
  if (consecutive_) return consecutive_->threshold();
  if (evaluation_) return evaluation_->threshold();
  return fixed_;
}

bool Curriculum::recordEpisode(bool success) {
  return consecutive_ ? consecutive_->record(success) : false;
}

bool Curriculum::evaluationDue(std::int64_t env_steps) const {
  return evaluation_ && evaluation_->evaluationDue(env_steps);
}

int Curriculum::evaluationEpisodes() const { return evaluation_ ? evaluation_->episodes() : 0; }

bool Curriculum::reportEvaluation(std::int64_t env_steps, double success_rate) {
  return evaluation_ ? evaluation_->report(env_steps, success_rate) : false;
}

void Curriculum::save(nn::BinaryWriter& w) const {
  w.tag("curriculum");
  w.pod(static_cast<std::int32_t>(type_));
  if (consecutive_) consecutive_->save(w);
  if (evaluation_) evaluation_->save(w);
}

void Curriculum::load(nn::BinaryReader& r) {
  r.expectTag("curriculum");
  if (r.pod<std::int32_t>() != static_cast<std::int32_t>(type_)) {
    throw std::runtime_error("checkpoint: the curriculum type differs from the config's");
  }
  if (consecutive_) consecutive_->load(r);
  if (evaluation_) evaluation_->load(r);
}

}  // namespace reach::agent
