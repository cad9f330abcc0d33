# Paper row: SAC | joints 1-3 | sparse | HER yes | 5000 episodes
# Paper result: avg d 0.109 m; success at 20/15/10/7/5/3 cm: 0.866 / 0.788 / 0.612 / - / 0.342 / -
name: sac_a1_sparse_her
algorithm: sac
reward: sparse
action_space: A1
episodes: 5000
num_envs: 16
max_tries: 1
seed: 1
hyperparameters:
  # Reach's recipe: five updates per episode of batch 64 on 128x128 networks (the
  # paper's: lr 3e-4, buffer 20000, batch 64, 256x256 networks).
  lr: 1.0e-3
  buffer_size: 20000
  batch_size: 64
  gamma: 0.98
  tau: 0.01
  hidden: [128, 128]
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 80  # five updates per episode (16 envs per vector step)
  entropy_coef: 0.007
  policy_average: 0.002  # Reach's recipe: deterministic actions from the averaged actor
  refine_iterations: 3  # Reach's recipe: final actions refined on the replay (rl/local_refiner.h)
  refine_restart: true  # Reach's recipe: also from the replay's best outcome (rl/local_refiner.h)
her:
  strategy: future
  k: 4
  tolerance_fraction: 0.5  # Reach's recipe: tolerance relabelling (rl/her.h)
  tolerance_scale: 4
curriculum:
  # Evaluation-based scheduling (the custom TD3's, on 40 noise-free episodes every 500
  # steps, lower at 75 %): the paper's 15-in-a-row rule stalls at 2-3 cm. Not every 160
  # steps as the other short SAC rows: joints 1-3 cannot put the hand within a few cm of
  # many targets, and sparse rewards at such thresholds then teach nothing (seeds 1-3:
  # 0.097 m avg d at 160, 0.059 at 500 without HER; 0.062 and 0.049 with HER).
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
checkpoint_every: 1000
# The paper's published result, for `reach-agent report` (threshold in m: success rate).
paper:
  note: "SAC | joints 1-3 | sparse | HER yes | 5000 episodes"
  avg_distance: 0.109
  success: {0.20: 0.866, 0.15: 0.788, 0.10: 0.612, 0.05: 0.342}
