#include "reach/agent/trainer.h"

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "reach/agent/action_space_adapter.h"
#include "reach/agent/agent_factory.h"
#include "reach/agent/checkpoint.h"
#include "reach/agent/curriculum_callback.h"
#include "reach/agent/curriculum_state.h"
#include "reach/agent/latent_model.h"
#include "reach/agent/progress.h"
#include "reach/agent/training_metrics.h"
#include "reach/common/atomic_file.h"
#include "reach/common/rng.h"
#include "reach/nn/binary_io.h"

namespace reach::agent {
namespace {

constexpr std::uint32_t kStateVersion = 1;
constexpr std::uint64_t kTrainEnvStream = 11, kCurriculumEnvStream = 12;
// learn() is stopped by the callback at episode counts, never by this step budget.
constexpr std::int64_t kUnboundedSteps = std::int64_t{1} << 50;

struct RunState {
  TrainCounters counters;
  double wall_time_s = 0.0;
  std::uint64_t csv_length = 0;
};

std::string saveState(const RunState& s, const Curriculum& curriculum,
                      const RollingStats& rolling) {
  nn::BinaryWriter w;
  w.tag("reach-agent-state");
  w.pod(kStateVersion);
  w.pod(static_cast<std::int32_t>(s.counters.stage));
  w.pod(s.counters.stage_episodes);
  w.pod(s.counters.episodes);
  w.pod(s.wall_time_s);
  w.pod(s.csv_length);
  curriculum.save(w);
  rolling.save(w);
  return w.bytes();
}

void loadState(const std::string& bytes, RunState& s, Curriculum& curriculum,
               RollingStats& rolling) {
  nn::BinaryReader r(bytes);
  r.expectTag("reach-agent-state");
  if (r.pod<std::uint32_t>() != kStateVersion) throw std::runtime_error("state: bad version");
  s.counters.stage = r.pod<std::int32_t>();
  s.counters.stage_episodes = r.pod<std::int64_t>();
  s.counters.episodes = r.pod<std::int64_t>();
  s.wall_time_s = r.pod<double>();
  s.csv_length = r.pod<std::uint64_t>();
  curriculum.load(r);
  rolling.load(r);
  if (!r.atEnd()) throw std::runtime_error("state: trailing bytes");
}

void validateStages(const ExperimentConfig& c) {
  for (std::size_t s = 1; s < c.stages.size(); ++s) {
    if (!c.stages[s].init_from_previous) continue;
    const auto prev = findActionSpace(c.stages[s - 1].action_space);
    const auto next = findActionSpace(c.stages[s].action_space);
    if (!prev || !next || !jointsNested(*prev, *next)) {
      throw std::invalid_argument("stages." + std::to_string(s) +
                                  ": init_from_previous needs the previous stage's joints");
    }
  }
}

// The state file agrees with the manifest that names it (both passed their checksums, so a
// disagreement means files of different checkpoints, or a bug).
void checkResumedState(const CheckpointFiles& files, const RunState& st) {
  const TrainCounters& k = st.counters;
  if (k.stage != files.stage || k.episodes != files.episodes || k.stage_episodes < 0 ||
      k.stage_episodes > k.episodes || !(st.wall_time_s >= 0.0)) {
    throw std::runtime_error(
        files.state + ": stage " + std::to_string(k.stage) + ", " + std::to_string(k.episodes) +
        " episodes (" + std::to_string(k.stage_episodes) + " in the stage), but " + files.manifest +
        " says stage " + std::to_string(files.stage) + ", " + std::to_string(files.episodes) +
        " episodes: the checkpoint's files do not belong together");
  }
}

// Everything one stage trains with.
struct StageEnvs {
  std::unique_ptr<rl::VecGoalEnv> train, curriculum;
};

StageEnvs makeStageEnvs(const ExperimentConfig& c, int stage, EnvProvider& envs,
                        const std::string& latent_model) {
  StageEnvs e;
  EnvRequest r{c.stages[stage].action_space, agentSpaceForStage(c, stage), c.num_envs,
               Rng::derived(c.seed, kTrainEnvStream + 100 * stage).next()};
  requestCameraObservation(c, latent_model, r);
  e.train = envs.makeEnv(c, r);
  if (c.curriculum.type == CurriculumType::kEvaluation) {
    r.num_envs = std::min(c.num_envs, c.curriculum.episodes);
    r.seed = Rng::derived(c.seed, kCurriculumEnvStream + 100 * stage).next();
    e.curriculum = envs.makeEnv(c, r);
  }
  return e;
}

}  // namespace

std::string agentSpaceForStage(const ExperimentConfig& c, int stage) {
  int last = stage;
  while (last + 1 < static_cast<int>(c.stages.size()) && c.stages[last + 1].init_from_previous) {
    ++last;
  }
  return c.stages[last].action_space;
}

std::string checkpointDirOf(const std::string& out_dir) {
  return (std::filesystem::path(out_dir) / "checkpoint").string();
}
std::string metricsCsvOf(const std::string& out_dir) {
  return (std::filesystem::path(out_dir) / "metrics.csv").string();
}

TrainOutcome train(const ExperimentConfig& c, const std::string& config_yaml, EnvProvider& envs,
                   const TrainOptions& o) {
  validateStages(c);
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<RunFolderLock> own_lock;
  if (!o.lock || o.lock->dir() != o.out_dir) own_lock.emplace(o.out_dir);
  std::filesystem::create_directories(o.out_dir);
  // The folder is locked: what a killed trainer was writing will never be renamed into place.
  removeLeftTemporaries(o.out_dir);
  removeLeftTemporaries(checkpointDirOf(o.out_dir));
  const std::string latent_model =
      c.observation.latent() ? prepareLatentModel(c, envs, o.out_dir, o.progress_stream) : "";
  CheckpointDir checkpoints(checkpointDirOf(o.out_dir));
  RunState st;
  RollingStats rolling;
  auto curriculum = std::make_unique<Curriculum>(c.curriculum);
  std::unique_ptr<rl::OffPolicyAgent> agent;
  // The agent is built from the first stage env's spec, so an env is made before the agent.
  std::optional<StageEnvs> stage_envs;
  std::optional<std::uint64_t> csv_resume;
  if (o.resume) {
    const auto files = checkpoints.latest();
    if (!files) throw std::runtime_error("--resume: no checkpoint in " + checkpoints.dir());
    checkStageInConfig(*files, static_cast<int>(c.stages.size()));
    loadState(nn::loadBytes(files->state), st, *curriculum, rolling);
    checkResumedState(*files, st);
    stage_envs = makeStageEnvs(c, st.counters.stage, envs, latent_model);
    agent =
        makeAgent(c, stage_envs->train->spec(), envs.goalOffsetInObs(), curriculum->threshold());
    agent->load(files->agent);
    agent->setSecondThread(o.second_thread);
    csv_resume = st.csv_length;
  }
  MetricsCsv csv(metricsCsvOf(o.out_dir), csv_resume);
  const double wall_base = st.wall_time_s;
  auto wall = [&] {
    return wall_base + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::optional<ProgressDisplay> progress;
  if (o.progress_stream) progress.emplace(o.progress_stream, o.interactive_progress);
  auto checkpoint = [&] {
    st.wall_time_s = wall();
    st.csv_length = csv.length();
    checkpoints.write(
        st.counters.episodes, st.counters.stage,
        [&](const std::string& path) { agent->save(path, true); },
        saveState(st, *curriculum, rolling), config_yaml);
  };

  TrainOutcome out;
  const int stages = static_cast<int>(c.stages.size());
  bool interrupted = false;
  for (int s = st.counters.stage; s < stages && !interrupted; ++s) {
    const Stage& stage = c.stages[s];
    if (s != st.counters.stage) {
      st.counters.stage = s;
      st.counters.stage_episodes = 0;
      stage_envs.reset();
    }
    if (!stage_envs) stage_envs = makeStageEnvs(c, s, envs, latent_model);
    if (!agent || (st.counters.stage_episodes == 0 && !stage.init_from_previous)) {
      curriculum = std::make_unique<Curriculum>(c.curriculum);
      agent =
          makeAgent(c, stage_envs->train->spec(), envs.goalOffsetInObs(), curriculum->threshold());
      agent->setSecondThread(o.second_thread);
    }
    applyThreshold(*agent, *stage_envs->train, stage_envs->curriculum.get(),
                   curriculum->threshold());
    CurriculumCallback cb(*curriculum, *stage_envs->train, stage_envs->curriculum.get(),
                          st.counters, rolling);
    cb.setInterrupt(o.interrupt);
    cb.setMetrics(&csv, c.metrics_every, wall);
    cb.setProgress(progress ? &*progress : nullptr, o.status, c.totalEpisodes(), stages);
    cb.setLearningRateSchedule(c.hp.lr_final_fraction, stage.episodes);
    // After the first call the same envs go on: the episodes in flight continue.
    bool continuing = false;
    while (st.counters.stage_episodes < stage.episodes) {
      // Boundaries at multiples of checkpoint_every over the whole run.
      const std::int64_t next =
          (st.counters.episodes / c.checkpoint_every + 1) * c.checkpoint_every;
      cb.stopAtStageEpisodes(
          std::min(stage.episodes, st.counters.stage_episodes + (next - st.counters.episodes)));
      agent->learn(*stage_envs->train, kUnboundedSteps, &cb, continuing);
      continuing = true;
      checkpoint();
      if (cb.interrupted()) {
        interrupted = true;
        break;
      }
    }
    if (progress) progress->finish(cb.progressInfo());
    if (o.status) o.status->update(cb.progressInfo(), wall(), true);
  }
  out.completed = !interrupted;
  out.episodes = st.counters.episodes;
  out.env_steps = agent->envSteps();
  out.updates = agent->updates();
  out.wall_time_s = wall();
  out.session_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.final_threshold = agent->rewardFunction().threshold;
  out.checkpoint_dir = checkpoints.dir();
  out.metrics_csv = csv.path();
  out.agent_space = agentSpaceForStage(c, std::min(st.counters.stage, stages - 1));
  out.agent = std::move(agent);
  return out;
}

}  // namespace reach::agent
