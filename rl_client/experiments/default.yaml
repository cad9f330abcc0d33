# The README's main job: SAC on all six joints (A3), sparse reward, HER (future, k = 4) and
# threshold scheduling on consecutive successes, 18000 one-step episodes.
# Aim (the paper's best row): avg d <= 0.021 m, >= 0.932 success at 5 cm, >= 0.816 at 3 cm,
# in under 60 s on a 2-core machine.
# Measured (2-core dev machine shared with other builds, seed 1; the numbers move with each
# change to the physics or the learner): training 49-51 s; avg d 0.024-0.029 m, success at
# 5 cm 0.892-0.896, at 3 cm 0.748-0.808, at 2 cm 0.578-0.696. The learner (SAC 128x128,
# batch 128, 2 updates per episode) is the larger half of the time; the server takes about
# 20 CPU-s on two threads.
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
  batch_size: 128
  gamma: 0.98
  tau: 0.01
  hidden: [128, 128]
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 32  # two updates per episode (16 envs per vector step)
  entropy_coef: 0.007 # the paper's fixed coefficient
her:
  strategy: future
  k: 4
curriculum:
  type: consecutive
  start: 0.20
  count: 15
  steps: {large: 0.02, small: 0.01, switch_at: 0.11}
  floor: 0.01
evaluation:
  episodes: 500
  seed: 987654321
  thresholds: [0.20, 0.15, 0.10, 0.07, 0.05, 0.03, 0.02, 0.01]
checkpoint_every: 6000
metrics_every: 100
# The paper's published result, for `reach-agent report` (threshold in m: success rate).
paper:
  note: "the paper's best row (SAC | joints 1-6 | sparse | HER yes | 18000 episodes); this config is tuned for speed"
  avg_distance: 0.021
  success: {0.10: 0.998, 0.07: 0.978, 0.05: 0.932, 0.03: 0.816}
