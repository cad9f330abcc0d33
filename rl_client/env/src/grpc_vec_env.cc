#include "reach/agent/grpc_vec_env.h"

#include <algorithm>
#include <deque>
#include <stdexcept>

#include "reach/common/observation_layout.h"
#include "reach/common/rng.h"
#include "reach/vision/rpc_frames.h"
#include "server_pool.h"

namespace reach::agent {
namespace {

using Flat = std::array<double, kObservationSize>;

constexpr std::uint64_t kEpisodeSeedStream = 3;

std::optional<v1::TargetMode> parseTargetMode(const std::string& name) {
  if (name == "whole_table") return v1::TARGET_MODE_WHOLE_TABLE;
  if (name == "half_table") return v1::TARGET_MODE_HALF_TABLE;
  if (name == "fixed") return v1::TARGET_MODE_FIXED;
  return std::nullopt;
}

std::optional<v1::AppearancePreset> parseAppearancePreset(const std::string& name) {
  if (name == "none") return v1::APPEARANCE_PRESET_NONE;
  if (name == "mild") return v1::APPEARANCE_PRESET_MILD;
  if (name == "strong") return v1::APPEARANCE_PRESET_STRONG;
  return std::nullopt;
}

Flat flatOf(const v1::Observation& o) {
  if (o.flat_size() != kObservationSize) {
    throw std::runtime_error("GrpcVecEnv: observation with " + std::to_string(o.flat_size()) +
                             " values, expected 12");
  }
  Flat f;
  std::copy(o.flat().begin(), o.flat().end(), f.begin());
  return f;
}

void writeColumn(const Flat& f, int col, rl::GoalObservationBatch& out) {
  for (int r = 0; r < kObservationSize; ++r) out.observation(r, col) = static_cast<rl::Real>(f[r]);
  for (int r = 0; r < kGoalSize; ++r) {
    out.achieved_goal(r, col) = static_cast<rl::Real>(f[kAchievedGoalOffset + r]);
    out.desired_goal(r, col) = static_cast<rl::Real>(f[kDesiredGoalOffset + r]);
  }
}

struct EnvState {
  int tries = 0;
  bool episode_active = false;
  bool lost = false;  // session recreated while its episode was in flight
  // The last step reset the session for the next episode (BatchItem.reset_after) and obs
  // is that episode's first observation: the caller's reset takes it without a call.
  bool prefetched = false;
  bool reset_after_sent = false;  // in the call in flight
  std::uint64_t episodes = 0;     // episodes started, for the derived episode seeds
  v1::ResetRequest reset;         // how the current episode was (or will be) reset
  Flat obs{};
  vision::Frame frame;                      // the episode's first camera frame (config.frames)
  vision::Frame next_frame;                 // with a prefetched reset: the next episode's
  vision::Frame background;                 // config.episode_backgrounds: without the target
  std::vector<TrajectoryPoint> trajectory;  // of the last step (config.trajectory_rate_hz)
};

Target xyzOf(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

void trajectoryOf(const v1::StepResult& r, std::vector<TrajectoryPoint>& out) {
  out.resize(static_cast<std::size_t>(r.trajectory_size()));
  for (int k = 0; k < r.trajectory_size(); ++k) {
    const v1::TrajectorySample& s = r.trajectory(k);
    TrajectoryPoint& p = out[k];
    p.t = s.t();
    p.q.assign(s.joint_positions().begin(), s.joint_positions().end());
    p.end_effector = xyzOf(s.end_effector());
    p.cylinder = xyzOf(s.cylinder());
    p.cylinder_axis = xyzOf(s.cylinder_axis());
  }
}

}  // namespace

// The episodes; the servers and sessions they run on are the pool's.
struct GrpcVecEnv::Impl final : SessionUser {
  GrpcEnvConfig config;
  ActionSpace action_space;
  rl::EnvSpec spec;
  v1::TargetMode mode = v1::TARGET_MODE_WHOLE_TABLE;
  GrpcEnvStats stats;              // the pool counts into it too
  std::optional<ServerPool> pool;  // once the config is checked
  std::vector<EnvState> envs;
  std::vector<std::uint8_t> dropped;
  std::vector<Target> episode_targets;
  std::deque<Target> queued_targets;
  std::vector<std::uint64_t> next_reset_seeds;  // for the next step's folded resets only
  std::optional<BaseExclusion> base_exclusion;
  std::optional<vision::CylinderGeometry> cylinder;
  std::array<double, kArmJoints> joint_targets{};
  std::vector<double> normalised;
  std::vector<std::uint8_t> recreated;  // per env: session recreated in this call

  explicit Impl(GrpcEnvConfig c);
  void checkConfig();
  void checkAppearance() const;
  v1::SessionOptions sessionOptions() const;
  void takeSpec(const v1::Spec& s);
  std::uint64_t nextEpisodeSeed(int i);
  void prepareReset(int i, std::optional<std::uint64_t> seed);
  // Reset the session right after this step: the episode ends with it whatever happens, and
  // the next episode's settings are known (no explicit targets queued).
  bool foldable(const EnvState& e) const {
    return config.fold_resets && queued_targets.empty() && e.tries + 1 >= config.max_tries;
  }
  bool takePrefetched(int i);
  void startEpisode(int i);
  void addItem(int i, bool reset, bool execute, bool reset_after = false);
  void fillItem(int i, v1::BatchItem& item, bool reset, bool execute, bool reset_after);
  void addSteps(const rl::ConstMatRef<rl::Real>& actions);
  void finishStep(int i, const v1::BatchItemResult& r, rl::StepBatch& out);
  void reportDropped(int i, rl::StepBatch& out);

  // SessionUser: what a recovery of the pool asks of the episodes.
  void sessionRecreated(int i) override;
  void fillReset(int i, v1::BatchItem& item) override { fillItem(i, item, true, false, false); }
  // The reset observation (and, with config.frames, the frame) of a reset item's result.
  void acceptReset(int i, const v1::BatchItemResult& r) override;
  // The target-free frames of these envs' new episodes (config.episode_backgrounds).
  void takeBackgrounds(std::vector<int> pending);
};

GrpcVecEnv::Impl::Impl(GrpcEnvConfig c) : config(std::move(c)) {
  checkConfig();
  pool.emplace(config, sessionOptions(), stats);
  envs.resize(config.num_envs);
  dropped.assign(config.num_envs, 0);
  recreated.assign(config.num_envs, 0);
  episode_targets.assign(config.num_envs, Target{});
  takeSpec(pool->readSpec());
  pool->openSessions(*this);
}

void GrpcVecEnv::Impl::checkConfig() {
  if (config.servers.empty()) throw std::invalid_argument("GrpcVecEnv: no servers");
  if (config.num_envs < 1) throw std::invalid_argument("GrpcVecEnv: num_envs must be >= 1");
  if (config.max_tries < 1) throw std::invalid_argument("GrpcVecEnv: max_tries must be >= 1");
  const auto space = findActionSpace(config.action_space);
  if (!space)
    throw std::invalid_argument("GrpcVecEnv: unknown action space " + config.action_space);
  action_space = *space;
  const auto parsed = parseTargetMode(config.target_mode);
  if (!parsed) {
    throw std::invalid_argument("GrpcVecEnv: unknown target mode " + config.target_mode);
  }
  mode = *parsed;
  checkAppearance();
  spec = {kObservationSize, kGoalSize, action_space.activeDims(), config.max_tries};
  normalised.resize(spec.action_dim);
  if (config.deadlines.call.count() <= 0 || config.deadlines.create.count() <= 0) {
    throw std::invalid_argument("GrpcVecEnv: call deadlines must be positive");
  }
}

void GrpcVecEnv::Impl::checkAppearance() const {
  if (!parseAppearancePreset(config.appearance.preset)) {
    throw std::invalid_argument("GrpcVecEnv: unknown appearance preset " +
                                config.appearance.preset + "; use none, mild or strong");
  }
  // A folded reset comes with a step; its background would need a call of its own anyway.
  if (config.episode_backgrounds && (!config.frames || config.fold_resets)) {
    throw std::invalid_argument("GrpcVecEnv: episode_backgrounds needs frames and no fold_resets");
  }
}

v1::SessionOptions GrpcVecEnv::Impl::sessionOptions() const {
  v1::SessionOptions o;
  o.set_physics_rate_hz(config.physics_rate_hz);
  o.set_timeout_s(config.sim_timeout_s);
  o.set_physical_cylinder(config.physical_cylinder);
  o.set_default_target_mode(mode);
  // Left unset for none: the request is byte for byte what it was before appearances.
  if (config.appearance.randomised()) {
    v1::AppearanceOptions& a = *o.mutable_appearance();
    a.set_preset(*parseAppearancePreset(config.appearance.preset));
    a.set_redraw_per_reset(config.appearance.redraw_per_reset);
    a.set_hide_camera_perturbation(config.appearance.hide_camera_perturbation);
  }
  return o;
}

// From the first server that answers; only the table refines the client-side target draws.
void GrpcVecEnv::Impl::takeSpec(const v1::Spec& s) {
  if (s.observation_layout_size() != 0 && s.observation_layout_size() != kObservationSize) {
    throw std::runtime_error("GrpcVecEnv: server observation has " +
                             std::to_string(s.observation_layout_size()) + " values");
  }
  if (s.has_table() && s.table().cylinder_radius() > 0.0) {
    cylinder = vision::CylinderGeometry{s.table().cylinder_radius(), s.table().cylinder_length(),
                                        s.table().surface_z()};
  }
  if (s.has_table() && s.table().base_exclusion_radius() > 0.0) {
    const auto& t = s.table();
    base_exclusion = BaseExclusion{t.base_exclusion_centre().x(), t.base_exclusion_centre().y(),
                                   t.base_exclusion_radius()};
  }
}

void GrpcVecEnv::Impl::sessionRecreated(int i) {
  EnvState& e = envs[i];
  e.prefetched = false;
  if (e.episode_active) e.lost = true;
  e.episode_active = false;
  // Recreated before its first reset (while constructing): its reset has no target mode yet.
  if (e.reset.target_mode() == v1::TARGET_MODE_UNSPECIFIED) e.reset.set_target_mode(mode);
}

// The seed of env i's next episode when the caller gives none: from the config seed, the
// env index and the episode count only, so a run replays from the config seed whatever
// the servers, sessions and reconnects were.
std::uint64_t GrpcVecEnv::Impl::nextEpisodeSeed(int i) {
  Rng env_seeds = Rng::derived(config.seed, kEpisodeSeedStream);
  std::uint64_t env_seed = 0;
  for (int k = 0; k <= i; ++k) env_seed = env_seeds.next();
  return Rng::derived(env_seed, envs[i].episodes).next();
}

void GrpcVecEnv::Impl::prepareReset(int i, std::optional<std::uint64_t> seed) {
  EnvState& e = envs[i];
  v1::ResetRequest& r = e.reset;
  r.Clear();
  const std::uint64_t derived = nextEpisodeSeed(i);
  ++e.episodes;
  if (!queued_targets.empty()) {
    const Target target = queued_targets.front();
    queued_targets.pop_front();
    r.set_target_mode(v1::TARGET_MODE_EXPLICIT);
    r.mutable_target()->set_x(target[0]);
    r.mutable_target()->set_y(target[1]);  // z: the server stands it on the table
    return;
  }
  r.set_target_mode(mode);
  r.set_seed(seed.value_or(derived));
}

// A render-only item after the reset: the session's draw (and clutter) stay the episode's.
// A server lost meanwhile resets its envs anew, so theirs are taken again.
void GrpcVecEnv::Impl::takeBackgrounds(std::vector<int> pending) {
  const std::vector<int> reset = pending;
  const auto inReset = [&reset](int i) {
    return std::find(reset.begin(), reset.end(), i) != reset.end();
  };
  while (!pending.empty()) {
    pool->begin();
    for (int i : pending) {
      v1::CameraRequest& cam = *pool->add(i).mutable_camera();
      cam.set_encoding(v1::IMAGE_ENCODING_RAW_RGB8);
      cam.set_hide_target(true);
    }
    const ServerPool::Failed failed = pool->call();
    pool->forEachResult([this](int i, const v1::BatchItemResult& r) {
      vision::frameOf(r.camera(), envs[i].background);
    });
    pending = failed.envs;
    for (int i : pool->recover(failed.servers, *this)) {
      if (!inReset(i)) continue;  // another episode: lost as in any other call
      envs[i].lost = false;       // reset again from the same request: nothing stepped yet
      if (std::find(pending.begin(), pending.end(), i) == pending.end()) pending.push_back(i);
    }
  }
}

void GrpcVecEnv::Impl::acceptReset(int i, const v1::BatchItemResult& r) {
  envs[i].obs = flatOf(r.reset_observation());
  if (config.frames) vision::frameOf(r.camera(), envs[i].frame);
  envs[i].prefetched = false;
  startEpisode(i);
}

// A reset answered by the last step's reset_after: no call.
bool GrpcVecEnv::Impl::takePrefetched(int i) {
  EnvState& e = envs[i];
  if (!e.prefetched || !queued_targets.empty()) return false;
  e.prefetched = false;
  e.lost = false;
  if (config.frames) std::swap(e.frame, e.next_frame);
  startEpisode(i);
  ++stats.folded_resets;
  return true;
}

void GrpcVecEnv::Impl::startEpisode(int i) {
  EnvState& e = envs[i];
  e.tries = 0;
  e.episode_active = true;
  for (int k = 0; k < kGoalSize; ++k) episode_targets[i][k] = e.obs[kDesiredGoalOffset + k];
}

void GrpcVecEnv::Impl::addItem(int i, bool reset, bool execute, bool reset_after) {
  fillItem(i, pool->add(i), reset, execute, reset_after);
}

void GrpcVecEnv::Impl::fillItem(int i, v1::BatchItem& item, bool reset, bool execute,
                                bool reset_after) {
  EnvState& e = envs[i];
  item.set_reset(reset);
  if (reset) *item.mutable_reset_request() = e.reset;
  item.set_reset_after(reset_after);
  if (reset_after) *item.mutable_reset_after_request() = e.reset;
  e.reset_after_sent = reset_after;
  if (config.frames && (reset || reset_after)) {
    item.mutable_camera()->set_encoding(v1::IMAGE_ENCODING_RAW_RGB8);
  }
  item.set_execute(execute);
  if (execute) {
    auto* ex = item.mutable_execute_request();
    ex->clear_joint_targets();
    for (double q : joint_targets) ex->add_joint_targets(q);
    ex->set_kind(v1::TARGET_KIND_ABSOLUTE);
    ex->set_trajectory_rate_hz(config.trajectory_rate_hz);
  }
}

// One execute item per env whose session still holds its episode.
void GrpcVecEnv::Impl::addSteps(const rl::ConstMatRef<rl::Real>& actions) {
  for (int i = 0; i < config.num_envs; ++i) {
    EnvState& e = envs[i];
    if (e.lost) continue;
    for (int a = 0; a < spec.action_dim; ++a) {
      normalised[a] = std::clamp(static_cast<double>(actions(a, i)), -1.0, 1.0);
    }
    action_space.toJointTargets(normalised, joint_targets);
    e.prefetched = false;  // stepped without a reset: the prefetched episode is under way
    const bool reset_after = foldable(e);
    if (reset_after) {
      prepareReset(i, next_reset_seeds.empty() ? std::nullopt
                                               : std::optional<std::uint64_t>(next_reset_seeds[i]));
    }
    addItem(i, false, true, reset_after);
  }
}

void GrpcVecEnv::Impl::finishStep(int i, const v1::BatchItemResult& r, rl::StepBatch& out) {
  EnvState& e = envs[i];
  e.obs = flatOf(r.step().observation());
  if (config.trajectory_rate_hz > 0.0) trajectoryOf(r.step(), e.trajectory);
  const double d = r.step().distance();
  const rl::RewardFunction& reward = config.reward;
  const bool success = d < reward.threshold;
  ++e.tries;
  const bool terminated = success || config.max_tries == 1;
  const bool truncated = !terminated && e.tries >= config.max_tries;
  e.episode_active = !(terminated || truncated);
  writeColumn(e.obs, i, out.obs);
  out.reward(i) = static_cast<rl::Real>(reward(d));
  out.distance(i) = static_cast<rl::Real>(d);
  out.terminated[i] = terminated;
  out.truncated[i] = truncated;
  out.success[i] = success;
  out.dropped[i] = 0;
  out.touched[i] = r.step().observation().contacts().arm_table();
  if (e.reset_after_sent) {
    // The server already started the next episode: keep its first observation for reset().
    e.obs = flatOf(r.reset_observation());
    if (config.frames) vision::frameOf(r.camera(), e.next_frame);
    e.prefetched = true;
    e.tries = 0;
    e.episode_active = true;
  }
}

void GrpcVecEnv::Impl::reportDropped(int i, rl::StepBatch& out) {
  EnvState& e = envs[i];
  ++stats.dropped_episodes;
  dropped[i] = 1;
  e.lost = false;
  e.episode_active = false;
  writeColumn(e.obs, i, out.obs);
  out.reward(i) = 0;
  out.distance(i) = 0;
  out.touched[i] = 0;
  out.terminated[i] = 0;
  out.truncated[i] = 1;
  out.success[i] = 0;
  out.dropped[i] = 1;
}

GrpcVecEnv::GrpcVecEnv(GrpcEnvConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}

GrpcVecEnv::~GrpcVecEnv() { impl_->pool->closeSessions(); }

rl::EnvSpec GrpcVecEnv::spec() const { return impl_->spec; }
int GrpcVecEnv::numEnvs() const { return impl_->config.num_envs; }

void GrpcVecEnv::reset(std::span<const std::uint8_t> mask,
                       std::span<const std::optional<std::uint64_t>> seeds,
                       rl::GoalObservationBatch& out) {
  Impl& m = *impl_;
  m.pool->begin();
  std::vector<int> sent;
  for (int i = 0; i < m.config.num_envs; ++i) {
    if (!mask[i]) continue;
    ++m.stats.resets;
    if (m.takePrefetched(i)) continue;
    EnvState& e = m.envs[i];
    m.prepareReset(i, i < static_cast<int>(seeds.size()) ? seeds[i] : std::nullopt);
    e.episode_active = false;  // the caller abandons it: a server loss now drops nothing
    e.lost = false;
    e.prefetched = false;
    m.addItem(i, true, false);
    sent.push_back(i);
  }
  if (!sent.empty()) {
    const ServerPool::Failed failed = m.pool->call();
    m.pool->forEachResult([&m](int i, const v1::BatchItemResult& r) { m.acceptReset(i, r); });
    m.pool->recover(failed.servers, m);
    if (m.config.episode_backgrounds) m.takeBackgrounds(std::move(sent));
  }
  for (int i = 0; i < m.config.num_envs; ++i) {
    if (mask[i]) writeColumn(m.envs[i].obs, i, out);
  }
}

void GrpcVecEnv::step(const rl::ConstMatRef<rl::Real>& actions, rl::StepBatch& out) {
  Impl& m = *impl_;
  if (actions.rows() != m.spec.action_dim || actions.cols() != m.config.num_envs) {
    throw std::invalid_argument("GrpcVecEnv::step: actions must be action_dim x num_envs");
  }
  std::fill(m.dropped.begin(), m.dropped.end(), 0);
  m.pool->begin();
  m.addSteps(actions);
  m.next_reset_seeds.clear();
  ++m.stats.steps;
  const ServerPool::Failed failed = m.pool->call();
  m.pool->forEachResult(
      [&m, &out](int i, const v1::BatchItemResult& r) { m.finishStep(i, r, out); });
  std::fill(m.recreated.begin(), m.recreated.end(), 0);
  for (int i : failed.envs) m.recreated[i] = 1;  // in flight: dropped even if moved
  for (int i : m.pool->recover(failed.servers, m)) m.recreated[i] = 1;
  for (int i = 0; i < m.config.num_envs; ++i) {
    if (m.recreated[i] || m.envs[i].lost) m.reportDropped(i, out);
  }
}

void GrpcVecEnv::setNextResetSeeds(std::span<const std::uint64_t> seeds) {
  if (static_cast<int>(seeds.size()) != impl_->config.num_envs) {
    throw std::invalid_argument("GrpcVecEnv::setNextResetSeeds: one seed per env");
  }
  impl_->next_reset_seeds.assign(seeds.begin(), seeds.end());
}

void GrpcVecEnv::setRewardFunction(const rl::RewardFunction& reward) {
  impl_->config.reward = reward;
}
const rl::RewardFunction& GrpcVecEnv::rewardFunction() const { return impl_->config.reward; }
std::span<const std::uint8_t> GrpcVecEnv::dropped() const { return impl_->dropped; }
void GrpcVecEnv::setTargets(std::vector<Target> targets) {
  impl_->queued_targets.assign(targets.begin(), targets.end());
}
std::size_t GrpcVecEnv::pendingTargets() const { return impl_->queued_targets.size(); }
std::optional<BaseExclusion> GrpcVecEnv::baseExclusion() const { return impl_->base_exclusion; }
std::span<const Target> GrpcVecEnv::episodeTargets() const { return impl_->episode_targets; }
std::span<const int> GrpcVecEnv::envServers() const { return impl_->pool->envServers(); }
std::vector<std::string> GrpcVecEnv::serverAddresses() const { return impl_->pool->addresses(); }
const ActionSpace& GrpcVecEnv::actionSpace() const { return impl_->action_space; }
const GrpcEnvStats& GrpcVecEnv::stats() const { return impl_->stats; }

std::span<const TrajectoryPoint> GrpcVecEnv::trajectory(int i) const {
  return impl_->envs.at(static_cast<std::size_t>(i)).trajectory;
}

const vision::Frame& GrpcVecEnv::frame(int i) const {
  if (!impl_->config.frames) throw std::logic_error("GrpcVecEnv: frames are off (config.frames)");
  return impl_->envs.at(static_cast<std::size_t>(i)).frame;
}

const vision::Frame& GrpcVecEnv::episodeBackground(int i) const {
  if (!impl_->config.episode_backgrounds) {
    throw std::logic_error("GrpcVecEnv: episode backgrounds are off (config.episode_backgrounds)");
  }
  return impl_->envs.at(static_cast<std::size_t>(i)).background;
}

std::optional<vision::CylinderGeometry> GrpcVecEnv::cylinderGeometry() const {
  return impl_->cylinder;
}

vision::Frame GrpcVecEnv::backgroundFrame() {
  v1::BatchItem item;
  item.set_reset(true);  // the arm at its initial pose; the target is hidden anyway
  item.mutable_reset_request()->set_target_mode(v1::TARGET_MODE_FIXED);
  item.mutable_camera()->set_hide_target(true);
  const v1::BatchItemResult r = impl_->pool->callAlone(0, std::move(item), "background frame");
  vision::Frame f;
  vision::frameOf(r.camera(), f);
  return f;
}

}  // namespace reach::agent
