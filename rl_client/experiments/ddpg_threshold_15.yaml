# The paper's custom DDPG (one critic, no target smoothing, no delay) with HER, actor output
# clipped to the action space and 10 % random actions, trained at a fixed threshold of
# 0.15 m. Paper: good at 15 and 10 cm, almost nothing learned at 5 cm.
name: ddpg_threshold_15
algorithm: ddpg
reward: dense
action_space: A1
episodes: 10000
num_envs: 16
seed: 1
hyperparameters:
  lr: 1.0e-3
  buffer_size: 20000
  batch_size: 100
  hidden: [256, 256]
  learning_starts: 500
  gradient_steps: 8
  exploration_noise: 0.1
  random_action_fraction: 0.1
her:
  strategy: future
  k: 4
curriculum:
  type: none
  threshold: 0.15
evaluation:
  episodes: 500
  seed: 987654321
checkpoint_every: 2000
# The paper's published result, for `reach-agent report` (threshold in m: success rate).
paper:
  note: "custom DDPG: good at 15 and 10 cm, almost nothing learned at 5 cm"
