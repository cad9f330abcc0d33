#include "reach/agent/curriculum_callback.h"

#include <algorithm>

namespace reach::agent {

void applyThreshold(rl::OffPolicyAgent& agent, rl::VecGoalEnv& env, rl::VecGoalEnv* eval_env,
                    double threshold) {
  rl::RewardFunction r = agent.rewardFunction();
  r.threshold = threshold;
  agent.setRewardFunction(r);
  env.setRewardFunction(r);
  if (eval_env) eval_env->setRewardFunction(r);
}

CurriculumCallback::CurriculumCallback(Curriculum& curriculum, rl::VecGoalEnv& env,
                                       rl::VecGoalEnv* eval_env, TrainCounters& counters,
                                       RollingStats& rolling)
    : curriculum_(curriculum),
      env_(env),
      eval_env_(eval_env),
      counters_(counters),
      rolling_(rolling) {}

void CurriculumCallback::setMetrics(MetricsCsv* csv, std::int64_t every,
                                    std::function<double()> wall_time) {
  csv_ = csv;
  metrics_every_ = every;
  wall_time_ = std::move(wall_time);
}

void CurriculumCallback::setProgress(ProgressDisplay* progress, RunStatusFile* status,
                                     std::int64_t total_episodes, int stages) {
  progress_ = progress;
  status_ = status;
  total_episodes_ = total_episodes;
  stages_ = stages;
}

void CurriculumCallback::setLearningRateSchedule(double final_fraction,
                                                 std::int64_t stage_episodes) {
  lr_final_fraction_ = final_fraction;
  lr_stage_episodes_ = stage_episodes;
}

ProgressInfo CurriculumCallback::progressInfo() const {
  ProgressInfo p;
  p.episodes = counters_.episodes;
  p.total_episodes = total_episodes_;
  p.threshold = curriculum_.threshold();
  p.rolling_success = rolling_.successRate();
  p.rolling_distance = rolling_.meanDistance();
  p.stage = counters_.stage;
  p.stages = stages_;
  return p;
}

void CurriculumCallback::onEpisodeEnd(rl::OffPolicyAgent& agent,
                                      const rl::EpisodeSummary& episode) {
  ++counters_.episodes;
  ++counters_.stage_episodes;
  rolling_.add(episode.success, episode.final_distance);
  if (curriculum_.recordEpisode(episode.success)) {
    applyThreshold(agent, env_, eval_env_, curriculum_.threshold());
    ++changes_;
  }
  if (csv_ && counters_.episodes % metrics_every_ == 0) {
    csv_->append(MetricsRow{counters_.episodes, agent.envSteps(), agent.updates(),
                            curriculum_.threshold(), rolling_.successRate(),
                            rolling_.meanDistance(), wall_time_ ? wall_time_() : 0.0});
  }
}

bool CurriculumCallback::onStep(rl::OffPolicyAgent& agent) {
  if (eval_env_ && curriculum_.evaluationDue(agent.envSteps())) {
    const rl::EvaluationResult r = agent.evaluate(*eval_env_, curriculum_.evaluationEpisodes());
    if (curriculum_.reportEvaluation(agent.envSteps(), r.success_rate)) {
      applyThreshold(agent, env_, eval_env_, curriculum_.threshold());
      ++changes_;
    }
  }
  if (lr_final_fraction_ != 1.0 && lr_stage_episodes_ > 0) {
    const double done =
        std::min(1.0, static_cast<double>(counters_.stage_episodes) / lr_stage_episodes_);
    agent.setLearningRateScale(1.0 - (1.0 - lr_final_fraction_) * done);
  }
  if (progress_ || status_) {
    const ProgressInfo info = progressInfo();
    if (progress_) progress_->update(info);
    if (status_) status_->update(info, wall_time_ ? wall_time_() : 0.0);
  }
  return counters_.stage_episodes < stop_at_ && !interrupted();
}

}  // namespace reach::agent
