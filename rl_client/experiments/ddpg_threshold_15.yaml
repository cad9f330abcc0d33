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
  # Reach's recipe: five updates per episode of batch 64 on 128x128 networks (the
  # paper's: lr 1e-3, buffer 2000, batch 100, 256x256 networks).
  lr: 1.0e-3
  buffer_size: 20000
  batch_size: 64
  gamma: 0.98
  tau: 0.01
  hidden: [128, 128]
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 80  # five updates per episode (16 envs per vector step)
  exploration_noise: 0.1
  random_action_fraction: 0.1
  policy_average: 0.002  # Reach's recipe: deterministic actions from the averaged actor
  refine_iterations: 3  # Reach's recipe: final actions refined on the replay (rl/local_refiner.h)
  refine_restart: true  # Reach's recipe: also from the replay's best outcome (rl/local_refiner.h)
her:
  strategy: future
  k: 4
  tolerance_fraction: 0.5  # Reach's recipe: tolerance relabelling (rl/her.h)
  tolerance_scale: 4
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
