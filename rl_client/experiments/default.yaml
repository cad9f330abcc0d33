# The README's main job: SAC on all six joints (A3), sparse reward, HER (future, k = 4),
# 18000 one-step episodes; threshold curriculum on noise-free evaluations (the custom TD3's
# schedule: 40 episodes every 500 steps, lower when 75 % succeed; ~1400 evaluation episodes
# on top of the 18000 training ones, no training data from them).
# Aim (the paper's best row): avg d <= 0.021 m, >= 0.932 success at 5 cm, >= 0.816 at 3 cm.
# Measured (2-core machine, load average 3-6 from other builds; seeds 1/2/3): avg d
# 0.025/0.030/0.022 m, 5 cm 0.916/0.896/0.960, 3 cm 0.786/0.780/0.794, 2 cm 0.566/0.596/0.590;
# 58-63 CPU-s (agent + server), wall 78-89 s under that load. Against the previous
# default (batch 128, 2 updates per episode, consecutive-success curriculum; seed 1 on the
# same tree: 0.040 m, 0.830, 0.606) the gain comes from more, smaller updates (batch 64,
# 5 per episode) and the evaluation curriculum, which does not stall at 2-3 cm. The bar is
# not met on every seed: results vary by seed because some seeds leave a region (the arm
# folded near the base, or beside it where joints 4/5 must bend sideways) unlearnt.
# gamma and tau have no effect: every episode is one terminal step, so targets are r.
# About 2 % of the eval targets (r > 0.92 m from the shoulder) cannot be reached within
# 1-2 cm without the arm hitting the table: the ceiling is 0.994 at 5 cm, 0.988 at 3 cm,
# 0.980 at 2 and 1 cm.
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
her:
  strategy: future
  k: 4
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
