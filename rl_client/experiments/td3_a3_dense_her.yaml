# Paper row: TD3 | joints 1-6 | dense | HER yes | 60000 episodes
# Paper result: avg d 0.046 m; success at 20/15/10/7/5/3 cm: - / - / 0.866 / 0.806 / 0.744 / 0.534
name: td3_a3_dense_her
algorithm: td3
reward: dense
# The paper's 6-joint TD3 continued the training of its 4-joint model.
stages:
  - {action_space: A2, episodes: 30000}
  - {action_space: A3, episodes: 30000, init_from_previous: true}
num_envs: 16
max_tries: 1
seed: 1
hyperparameters:
  lr: 1.0e-3
  buffer_size: 2000
  batch_size: 100
  gamma: 0.98
  tau: 0.005
  hidden: [256, 256]
  learning_starts: 500
  train_freq: 1
  gradient_steps: 8
  exploration_noise: 0.1
  policy_noise: 0.2
  noise_clip: 0.5
  policy_delay: 2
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
  note: "TD3 | joints 1-6 | dense | HER yes | 60000 episodes"
  avg_distance: 0.046
  success: {0.10: 0.866, 0.07: 0.806, 0.05: 0.744, 0.03: 0.534}
