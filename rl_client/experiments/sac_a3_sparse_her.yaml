# Paper row: SAC | joints 1-6 | sparse | HER yes | 18000 episodes
# Paper result: avg d 0.021 m; success at 20/15/10/7/5/3 cm: - / - / 0.998 / 0.978 / 0.932 / 0.816
name: sac_a3_sparse_her
algorithm: sac
reward: sparse
action_space: A3
episodes: 18000
num_envs: 16
max_tries: 1
seed: 1
hyperparameters:
  lr: 3.0e-4
  buffer_size: 20000
  batch_size: 64
  gamma: 0.98
  tau: 0.005
  hidden: [256, 256]
  learning_starts: 500
  train_freq: 1
  gradient_steps: 8
  entropy_coef: 0.007
her:
  strategy: future
  k: 4
curriculum:
  type: consecutive
  start: 0.20
  count: 15
  steps: {large: 0.02, small: 0.01, switch_at: 0.11}
  floor: 0.02
evaluation:
  episodes: 500
  seed: 987654321
checkpoint_every: 1000
# The paper's published result, for `reach-agent report` (threshold in m: success rate).
paper:
  note: "SAC | joints 1-6 | sparse | HER yes | 18000 episodes"
  avg_distance: 0.021
  success: {0.10: 0.998, 0.07: 0.978, 0.05: 0.932, 0.03: 0.816}
