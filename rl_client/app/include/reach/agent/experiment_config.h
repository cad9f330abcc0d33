#pragma once
// One training experiment as read from a YAML file (rl_client/experiments/*.yaml). Plain data:
// the YAML parsing lives in experiment_config.cc so yaml-cpp stays out of every other file.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace reach::agent {

enum class Algorithm { kTd3, kSac, kDdpg };
const char* algorithmName(Algorithm a);

struct Hyperparameters {
  double actor_lr = 3e-4, critic_lr = 3e-4;
  int buffer_size = 20000;
  int batch_size = 64;
  double gamma = 0.98;
  double tau = 0.005;
  std::vector<int> hidden = {256, 256};
  std::int64_t learning_starts = 1000;
  int train_freq = 1;              // vector steps between training rounds
  int gradient_steps = 16;         // updates per round
  bool overlap_collection = true;  // train while the server simulates the step
  bool normalize = true;
  double bc_weight = 0.0;  // cloning of replayed actions (rl/hindsight_bc.h)
  // Deterministic actions from a Polyak average of the actor (rl/policy_average.h); 0: off.
  double policy_average = 0.0;
  // Deterministic actions refined on a local model of the replay (rl/local_refiner.h); 0: off.
  int refine_iterations = 0;
  int refine_neighbours = 64;
  double refine_damping = 1e-2, refine_trust = 0.3;
  // Refined exploration (rl/local_refiner.h): share of exploration actions, their noise.
  double refine_explore_fraction = 0.0, refine_explore_noise = 0.01;
  // Start the refinement from the replay's best outcome when it beats the policy's.
  bool refine_restart = false;
  // Local models of contact-free outcomes only (rl/local_refiner.h, RefineConfig::contact_free).
  bool refine_contact_free = false;
  // The local model through the nearest neighbour's outcome (RefineConfig::anchor).
  bool refine_anchor = false;
  std::string bc_filter = "q";  // q (critics rate the replayed action higher) | success
  // Learning rates fall linearly over each stage to this fraction of lr (1: constant).
  double lr_final_fraction = 1.0;
  // TD3 / DDPG
  double exploration_noise = 0.1;
  double policy_noise = 0.2, noise_clip = 0.5;
  int policy_delay = 2;
  double random_action_fraction = 0.0;  // 0.1 for the custom DDPG by default
  // SAC: a fixed entropy coefficient, or automatic tuning when unset.
  std::optional<double> entropy_coef;
  double initial_alpha = 0.05;
  double alpha_lr = 3e-4;
  std::optional<double> target_entropy;
};

struct HerSettings {
  std::string strategy = "future";  // none | future | final | episode | neighbour (rl/her.h)
  int k = 4;
  // Tolerance relabelling (rl/her.h): share of samples whose threshold is relabelled, up to
  // tolerance_scale times the current one; 0: off.
  double tolerance_fraction = 0.0;
  double tolerance_scale = 8.0;
  int candidates = 256;  // neighbour: stored episodes drawn per relabelled sample
};

struct Stage {
  std::string action_space = "A3";
  std::int64_t episodes = 0;
  bool init_from_previous = true;
};

enum class CurriculumType { kNone, kConsecutive, kEvaluation };

struct CurriculumSettings {
  CurriculumType type = CurriculumType::kConsecutive;
  double start = 0.20;  // also the fixed threshold when type is none
  double floor = 0.02;
  double large_step = 0.02, small_step = 0.01, switch_at = 0.11;
  int count = 15;  // consecutive: successes in a row
  // evaluation: every_steps env steps, `episodes` noise-free episodes, lower at success_rate.
  std::int64_t every_steps = 1000;
  int episodes = 100;
  double success_rate = 0.95;
};

// What the agent observes of the target. truth: the simulator's position (the paper's
// ground-truth rows). latent: the feature points of an autoencoder trained, before the
// agent, on top-view frames alone (vision/feature_point_autoencoder.h); the agent's actor
// then sees [end effector, joints, latent] and never the target's position. Its critics see
// the same, or (critic_sees_target, an asymmetric actor-critic) the target's position too,
// in training only: evaluation runs the actor alone.
// pixels: the actor sees [end effector, joints] and the frame itself (downsampled by
// pixel_downsample), through a keypoint encoder trained end to end with it
// (nn/keypoint_encoder.h: channels, points); its critics see the target (critic_sees_target
// must be set: a critic that reads frames is not built).
struct ObservationSettings {
  std::string source = "truth";  // truth | latent | pixels
  bool critic_sees_target = false;
  // The autoencoder (latent only): frames recorded from the server, its training.
  int frames = 3000;
  int epochs = 20;
  int points = 8;  // feature points of the autoencoder or the pixel actor's encoder
  double foreground_weight = 50.0;
  // The pixel actor (pixels only).
  int pixel_downsample = 3;
  std::vector<int> channels = {8, 8};
  bool latent() const { return source == "latent"; }
  bool pixels() const { return source == "pixels"; }
  // Whether the actor sees the camera instead of the target's position.
  bool fromCamera() const { return latent() || pixels(); }
};

// The sessions' look (the YAML's `env:` block): the server's appearance randomisation
// (SessionOptions.appearance). none: the frames as they always were.
struct EnvSettings {
  std::string appearance = "none";           // none | mild | strong
  bool appearance_redraw_per_reset = false;  // everything drawn anew at each reset
  bool hide_camera_perturbation = false;     // frames report the nominal camera
  bool randomised() const { return appearance != "none"; }
};

struct EvaluationSettings {
  int episodes = 500;
  // Never used by training: training seeds derive from `seed`, evaluation targets from this.
  std::uint64_t seed = 987654321;
  std::vector<double> thresholds = {0.20, 0.15, 0.10, 0.07, 0.05, 0.03, 0.02, 0.01};
};

// The paper's published result for this experiment (the YAML's optional `paper:` block), so
// that `reach-agent report` can set a reproduction beside it. Every field may be absent: some
// of the paper's results are only described in words.
struct PaperResult {
  std::optional<double> avg_distance;  // m
  std::map<double, double> success;    // threshold (m) -> success rate
  std::string note;
  // The best this scene allows on the evaluation targets where the paper's number lies beyond
  // it (measured, e.g. by bench/sim/a1_ceiling.cc): the bar a seed must reach there instead.
  std::optional<double> ceiling_avg_distance;
  std::map<double, double> ceiling_success;
};

struct ExperimentConfig {
  std::string name = "experiment";
  Algorithm algorithm = Algorithm::kSac;
  Hyperparameters hp;
  std::string reward = "sparse";  // sparse | dense | extra_dense
  HerSettings her;
  std::vector<Stage> stages;  // at least one; the top-level action_space/episodes make one
  CurriculumSettings curriculum;
  int max_tries = 1;
  int num_envs = 32;
  std::uint64_t seed = 1;
  EvaluationSettings evaluation;
  ObservationSettings observation;
  std::int64_t checkpoint_every = 2000;  // episodes
  std::int64_t metrics_every = 100;      // episodes between metrics CSV rows
  std::string target_mode = "whole_table";
  // Session physics (0: the server's defaults, 240 Hz and 5 s). Episodes cost simulated time
  // until the arm settles, so the rate sets the server's episodes per second.
  double physics_rate_hz = 0.0;
  double sim_timeout_s = 0.0;
  EnvSettings env;
  std::optional<PaperResult> paper;

  std::int64_t totalEpisodes() const;
};

// "key=value" overrides with dotted keys (e.g. hyperparameters.batch_size=128), applied to the
// YAML before validation. Throws std::invalid_argument with the offending key or value.
ExperimentConfig parseExperimentConfig(const std::string& yaml_text,
                                       const std::vector<std::string>& overrides = {});
ExperimentConfig loadExperimentConfig(const std::string& path,
                                      const std::vector<std::string>& overrides = {});
// The override that makes the experiment train `total` episodes: the top-level episodes, or
// the last stage's (the earlier stages keep theirs).
std::string totalEpisodesOverride(const std::string& yaml_text, std::int64_t total);
std::string readTextFile(const std::string& path);
// Inside a catch block of std::invalid_argument: rethrows the config error in flight with
// where the config came from (a file) in its message.
[[noreturn]] void rethrowConfigErrorFrom(const std::string& source);
// The YAML text with the overrides applied (stored in checkpoints so a resume or an
// evaluation sees exactly the configuration that trained).
std::string applyOverrides(const std::string& yaml_text, const std::vector<std::string>& overrides);

}  // namespace reach::agent
