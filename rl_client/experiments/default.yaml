# The README's main job: SAC on all six joints (A3), sparse reward, HER (future, k = 4),
# 18000 one-step episodes; threshold curriculum on noise-free evaluations (the custom TD3's
# schedule: 40 episodes every 500 steps, lower when 75 % succeed; ~1400 evaluation episodes
# on top of the 18000 training ones, no training data from them).
# Aim (the paper's best row): avg d <= 0.021 m, >= 0.932 success at 5 cm, >= 0.816 at 3 cm.
# Beyond the paper, three additions that all keep the sparse reward:
# - Q-filtered cloning of replayed actions (bc_weight; rl/hindsight_bc.h). A
#   hindsight-relabelled transition is an exact demonstration (that action reaches that goal);
#   where the critics rate it above the policy's own action the actor is pulled toward it.
#   Without it the actor stays on the inverse-kinematics branch it started on and seeds leave
#   the region beside the base (x > 0.2, y > 0.25: wrist turned sideways) unlearnt.
# - Tolerance relabelling (her.tolerance_*; rl/her.h): half the samples get a looser
#   threshold (1-4x the current one, log-uniform) and the critics see each sample's
#   threshold. Once the curriculum is at 2 cm a target missed by 10 cm has no gradient at
#   that threshold; at a looser one it has, and the critic learns both from the same data.
# - A Polyak average of the actor gives the deterministic actions (policy_average;
#   rl/policy_average.h): the live actor jitters from batch to batch by about a centimetre.
# Measured (this config, seeds 1/2/3, 2-core machine): avg d 0.0158/0.0154/0.0153 m,
# 5 cm 0.980/0.982/0.976, 3 cm 0.928/0.930/0.930, 10 cm 1.000/0.996/0.996, 1 cm
# 0.25/0.36/0.29; 39-43 s of training. Seeds 4/5: 0.0169/0.0168 m.
# Steps (seeds 1/2/3, avg d in m): cloning only 0.0226/0.0258/0.0249; + average
# 0.0180/0.0227/0.0234; + tolerance relabelling up to 8x 0.0170/0.0188/0.0204 (seeds 4/5
# 0.0164/0.0206), up to 4x (this file) as above. The scale matters more than it should:
# 2x 0.032/0.037, 3x 0.026/0.026, 5x 0.020/0.022, 16x 0.018/0.020 (seeds 1/2); 4x was best
# on all five seeds tried. Without any of the three (sac_a3_sparse_her.yaml's recipe)
# seeds 1/2: 0.0242/0.0354 m.
# The bulk error is still ~1 cm: a 2 cm sparse threshold gives no gradient inside it; lower
# floors did not help (1 cm: 0.036 m with cloning only; 1 / 1.5 cm with the 8x relabelling:
# 0.0189/0.0218, 0.0167/0.0184 m).
# gamma and tau have no effect: every episode is one terminal step, so targets are r.
# About 2 % of the eval targets (r > 0.92 m from the shoulder) cannot be reached within
# 1-2 cm without the arm hitting the table.
name: default
algorithm: sac
reward: sparse
action_space: A3
episodes: 18000
num_envs: 16
max_tries: 1
seed: 1
# Every episode simulates until the arm settles (1 mm over 0.1 s): 120 Hz halves the
# server's work per episode against the default 240 Hz, at the cost of coarser contacts.
physics_rate_hz: 120
hyperparameters:
  lr: 1.0e-3
  buffer_size: 20000
  batch_size: 64
  gamma: 0.98
  tau: 0.01
  hidden: [128, 128]
  learning_starts: 2000
  train_freq: 1
  gradient_steps: 80  # five updates per episode (16 envs per vector step)
  entropy_coef: 0.007 # the paper's fixed coefficient
  bc_weight: 1.0      # Q-filtered cloning of replayed actions (see above)
  policy_average: 0.002  # deterministic actions from a Polyak average of the actor (see above)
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
