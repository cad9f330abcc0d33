# The README's main job: SAC on all six joints (A3), sparse reward, HER (future, k = 4),
# 18000 one-step episodes; threshold curriculum on noise-free evaluations (the custom TD3's
# schedule: 40 episodes every 500 steps, lower when 75 % succeed; ~1400 evaluation episodes
# on top of the 18000 training ones, no training data from them).
# Aim (the paper's best row): avg d <= 0.021 m, >= 0.932 success at 5 cm, >= 0.816 at 3 cm.
# Beyond the paper, two additions that keep the sparse reward:
# - Tolerance relabelling (her.tolerance_*; rl/her.h): half the samples get a looser
#   threshold (1-4x the current one, log-uniform) and the critics see each sample's
#   threshold. Once the curriculum is at 2 cm a target missed by 10 cm has no gradient at
#   that threshold; at a looser one it has, and the critic learns both from the same data.
# - A Polyak average of the actor gives the deterministic actions (policy_average;
#   rl/policy_average.h): the live actor jitters from batch to batch by about a centimetre.
# - The final actions are refined on the replay (refine_iterations; rl/local_refiner.h): an
#   affine model fitted to the outcomes of the 64 replayed actions nearest the policy's, three
#   damped Gauss-Newton steps. The sparse critic says nothing inside 2 cm; the replay's
#   outcomes do. Nothing is simulated; the curriculum judges the policy alone;
#   `reach-agent eval --refine-iterations 0` evaluates the policy alone.
# - Refined exploration (refine_explore_*): half the exploration actions are the refined
#   deterministic action plus noise of 0.01 action units, so the replay gathers outcomes near
#   the solutions, where the local models are fitted.
# - Contact-free, anchored models (refine_contact_free, refine_anchor; rl/local_refiner.h):
#   only transitions whose joints reached their command serve as neighbours and restarts, and
#   the model passes through the nearest neighbour's outcome. With models of every transition,
#   58 % of the final reaches (seed 1) ended pressed into the table, where the arm's stop moves
#   by up to 5 mm for 2e-4 of action (the contact solver's); those missed by 7.4 mm on
#   average, the free ones by 2.3 mm. Now 11 of 500 touch it (304 before; `reach-agent eval`
#   prints the count).
# Measured (this config, 2026-12-21, seeds 1/2/3, 2-core machine): avg d 0.0018/0.0016/0.0016 m;
# 1 cm 0.980/0.978/0.980; 2 cm 0.984 on all three (the scene's ceiling); 5 cm 0.996-0.998; on
# targets never used in development (eval --seed 20261221) 0.0017/0.0013/0.0015 m, 1 cm 0.986,
# 2 cm 0.988; the policy alone (eval --refine-iterations 0) 0.0090/0.0069/0.0078 m, 1 cm
# 0.68/0.87/0.76. Training 28-29 s. Contact-free models alone (seed 1): 0.0023 m, the anchor
# at evaluation on top 0.0016 m. The targets beyond the arm's reach (a dozen; eight by more
# than 2 cm) add about 0.75 mm to the mean; the others average 0.8-1.1 mm.
# Before them (refine_restart alone, below): avg d 0.0053/0.0048/0.0048 m.
# Earlier (seeds 1/2/3, 2-core machine): avg d 0.0053/0.0058/0.0048 m; 5 cm
# 0.998/0.994/0.996; 3 cm 0.988 on all three; 2 cm 0.972/0.976/0.976; 1 cm 0.914/0.868/0.884;
# 10 cm 1.000; the policy alone (eval --refine-iterations 0) 0.0105/0.0103/0.0097 m. Without
# refined exploration 0.0073/0.0091/0.0091 m (1 cm 0.83/0.80/0.73), the policy alone then
# 0.0119/0.0136/0.0146 m (1 cm 0.49/0.55/0.43).
# With refine_restart (2026-12-21; the refinement also starts from the replay's best outcome,
# in exploration too, so training changed): avg d 0.0053/0.0048/0.0048 m, 2 cm
# 0.964/0.974/0.964, 1 cm 0.888/0.912/0.908; the policy alone 0.010/0.010/0.012 m.
# Refined exploration (avg d, seeds 1/2/3): fraction 0.5, noise 0.02 0.0058/0.0068/0.0053;
# 0.005 0.0051/0.0057/0.0051; fraction 1 (noise 0.02) 0.0085/0.0085/0.0075; noise 0.01, 0.3
# 0.0054/0.0073/0.0055; 0.7 0.0052/0.0062/0.0055. It costs ~3 % of the wall time (0.3 ms
# per refined action on the learner's thread; scripts/bench-train.sh: 55.0 vs 53.3 s).
# Refinement settings (evaluation only, avg d, seeds 1/2/3): 1 step 0.0078/0.0095/0.0100,
# 6 steps 0.0076/0.0098/0.0091, 32 neighbours 0.0075/0.0089/0.0091, 128 0.0079/0.0095/0.0093,
# damping 3e-2 0.0076/0.0088/0.0095; damping 1e-4 (seed 1) 0.0170, worse than none.
# How it got here (avg d in m, seeds 1/2/3 unless said): paper recipe on Reach's update
# schedule 0.0242/0.0354 (seeds 1/2); + Q-filtered cloning of replayed actions (bc_weight 1,
# rl/hindsight_bc.h, which got seeds off a wrong inverse-kinematics branch beside the base)
# 0.0226/0.0258/0.0249; + averaged actor 0.0180/0.0227/0.0234; + tolerance relabelling up
# to 8x 0.0170/0.0188/0.0204, up to 4x 0.0158/0.0154/0.0153. With tolerance relabelling the
# cloning no longer helps: without it (and 1000 random warm-up episodes instead of 2000)
# 0.0123/0.0131/0.0114. The scale matters more than it should: 2x 0.032/0.037, 3x
# 0.026/0.026, 5x 0.020/0.022, 16x 0.018/0.020 (seeds 1/2, with cloning); 4x was best on the
# five seeds tried. Physics at 120 Hz instead of 240: 0.0130/0.0137 (seeds 1/2).
# The policy alone misses by ~1 cm (median): a 2 cm sparse threshold gives no gradient
# inside it; lower floors did not help (1 cm: 0.036 m with cloning only; 1 / 1.5 cm with
# the 8x relabelling: 0.0189/0.0218, 0.0167/0.0184 m). The simulation allows ~0.1 mm
# (tests/sim/reachability_test.cc).
# gamma and tau have no effect: every episode is one terminal step, so targets are r.
# 8 of the 500 eval targets (the table's far corners) lie more than 2 cm beyond the arm's
# length: 0.984 at 2 cm is the most any policy can show (tests/sim/reachability_test.cc).
name: default
algorithm: sac
reward: sparse
action_space: A3
episodes: 18000
num_envs: 16
max_tries: 1
seed: 1
hyperparameters:
  lr: 1.0e-3
  buffer_size: 20000
  batch_size: 64
  gamma: 0.98
  tau: 0.01
  hidden: [128, 128]
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 80  # five updates per episode (16 envs per vector step)
  entropy_coef: 0.007 # the paper's fixed coefficient
  policy_average: 0.002  # deterministic actions from a Polyak average of the actor (see above)
  refine_iterations: 3  # deterministic actions refined on the replay's local model (see above)
  refine_restart: true  # Reach's recipe: also from the replay's best outcome (rl/local_refiner.h)
  refine_contact_free: true  # models of reaches that met no table only (see above)
  refine_anchor: true  # the model through the nearest neighbour's outcome (see above)
  refine_explore_fraction: 0.5  # half the exploration actions refined + noise (see above)
  refine_explore_noise: 0.01
her:
  strategy: future
  k: 4
  tolerance_fraction: 0.5  # half the samples get a looser threshold, up to 4x (see above)
  tolerance_scale: 4
curriculum:
  type: evaluation
  start: 0.20
  every_steps: 500
  episodes: 40
  success_rate: 0.75
  step: {large: 0.02, small: 0.01, switch_at: 0.11}
  floor: 0.02
evaluation:
  episodes: 500
  seed: 987654321
  thresholds: [0.20, 0.15, 0.10, 0.07, 0.05, 0.03, 0.02, 0.01]
checkpoint_every: 6000
metrics_every: 100
# The paper's published result, for `reach-agent report` (threshold in m: success rate).
paper:
  note: "the paper's best row (SAC | joints 1-6 | sparse | HER yes | 18000 episodes)"
  avg_distance: 0.021
  success: {0.10: 0.998, 0.07: 0.978, 0.05: 0.932, 0.03: 0.816}
