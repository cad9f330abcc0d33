# The paper's custom TD3 with evaluation-based threshold scheduling: every 1000 steps 100
# noise-free episodes; the threshold goes down when 95 % of them succeed. Joints 1-3, dense
# reward, no HER, 25000 steps (one-step episodes: 25000 episodes).
# Paper result: avg d 0.057 m; success 0.994 / 0.979 / 0.886 / 0.498 at 20 / 15 / 10 / 5 cm.
name: td3_custom_eval_schedule
algorithm: td3
reward: dense
action_space: A1
episodes: 25000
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
  policy_noise: 0.2
  noise_clip: 0.5
  policy_average: 0.002  # Reach's recipe: deterministic actions from the averaged actor
  refine_iterations: 3  # Reach's recipe: final actions refined on the replay (rl/local_refiner.h)
  refine_restart: true  # Reach's recipe: also from the replay's best outcome (rl/local_refiner.h)
her:
  strategy: none
  # Reach's recipe: tolerance relabelling (rl/her.h). Not hindsight: the looser thresholds
  # are drawn independently of what the episode achieved, and no achieved goal ever
  # becomes a desired one, so the row stays a no-HER row.
  tolerance_fraction: 0.5
  tolerance_scale: 4
curriculum:
  type: evaluation
  start: 0.20
  every_steps: 1000
  episodes: 100
  success_rate: 0.95
  step: {large: 0.02, small: 0.01, switch_at: 0.11}
  floor: 0.02
evaluation:
  episodes: 500
  seed: 987654321
checkpoint_every: 5000
# The paper's published result, for `reach-agent report` (threshold in m: success rate).
paper:
  note: "custom TD3 with evaluation-based threshold scheduling | joints 1-3 | dense | HER no | 25000 steps"
  avg_distance: 0.057
  success: {0.20: 0.994, 0.15: 0.979, 0.10: 0.886, 0.05: 0.498}
  # No A1 policy reaches more at 15 cm on the 500 evaluation targets in this scene (solid
  # table): bench/sim/a1_ceiling.cc, docs/reproduction.md. The paper's number lies above it.
  ceiling: {success: {0.15: 0.974}}
