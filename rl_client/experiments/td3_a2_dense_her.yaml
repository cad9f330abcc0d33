# Paper row: TD3 | joints 1-3,5 | dense | HER yes | 30000 episodes
# Paper result: avg d 0.024 m; success at 20/15/10/7/5/3 cm: - / - / 0.982 / 0.958 / 0.924 / 0.766
name: td3_a2_dense_her
algorithm: td3
reward: dense
action_space: A2
episodes: 30000
num_envs: 16
max_tries: 1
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
  policy_noise: 0.2
  noise_clip: 0.5
  policy_delay: 2
  policy_average: 0.002  # Reach's recipe: deterministic actions from the averaged actor
  refine_iterations: 3  # Reach's recipe: final actions refined on the replay (rl/local_refiner.h)
  refine_restart: true  # Reach's recipe: also from the replay's best outcome (rl/local_refiner.h)
  # The default's refinement (rl/local_refiner.h): models of reaches that met no table only,
  # through the nearest neighbour's outcome, and half the exploration actions refined + noise
  # of 0.01. Seeds 1/2/3 (2026-12-21): avg d 0.0084/0.0079/0.0069 -> 0.0025/0.0026/0.0025 m,
  # 3 cm 0.968/0.970/0.966 -> 0.972/0.972/0.970, 1 cm 0.636/0.738/0.802 -> 0.948 on all three;
  # training 33-34 s on its own (it was ~45 s: free reaches settle sooner than pressed ones).
  # At evaluation alone, on the old checkpoints, contact-free models were far worse (0.036 m
  # for seed 1): the replay then held few free outcomes near the targets.
  refine_contact_free: true
  refine_anchor: true
  refine_explore_fraction: 0.5
  refine_explore_noise: 0.01
her:
  strategy: future
  k: 4
  tolerance_fraction: 0.5  # Reach's recipe: tolerance relabelling (rl/her.h)
  tolerance_scale: 4
curriculum:
  # Evaluation-based scheduling (the custom TD3's, on 40 noise-free episodes every 500
  # steps, lower at 75 %): the paper's 15-in-a-row rule stalls at 2-3 cm.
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
  note: "TD3 | joints 1-3,5 | dense | HER yes | 30000 episodes"
  avg_distance: 0.024
  success: {0.10: 0.982, 0.07: 0.958, 0.05: 0.924, 0.03: 0.766}
