# Paper row: TD3 | joints 1-3 | dense | HER no | 10000 episodes
# Paper result: avg d 0.057 m; success at 20/15/10/7/5/3 cm: 0.999 / 0.978 / 0.872 / - / 0.542 / -
name: td3_a1_dense_noher
algorithm: td3
reward: dense
action_space: A1
episodes: 10000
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
  refine_iterations: 6  # Reach's recipe: final actions refined on the replay (rl/local_refiner.h)
  refine_restart: true  # Reach's recipe: also from the replay's best outcome (rl/local_refiner.h)
  # The model through the nearest neighbour's outcome, six steps instead of three
  # (rl/local_refiner.h). With joints 1-3 the hand reaches the table's targets only by
  # pressing on it, where outcomes jump by centimetres, so contact-free models do not apply.
  # Evaluation only (same checkpoints), 15 cm on seeds 1/2/3: HER 0.972/0.974/0.974 ->
  # 0.974 on all three, no HER 0.972/0.972/0.974 -> 0.974 (the scene's ceiling); 20 cm
  # 0.998 -> 1.000 where it was short. On unseen targets (eval --seed 20261221) it is
  # neutral: 0.984 at 15 cm either way, 10 cm 0.912 -> 0.908-0.912.
  refine_anchor: true
her:
  strategy: none
  # Reach's recipe: tolerance relabelling (rl/her.h). Not hindsight: the looser thresholds
  # are drawn independently of what the episode achieved, and no achieved goal ever
  # becomes a desired one, so the row stays a no-HER row.
  tolerance_fraction: 0.5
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
  note: "TD3 | joints 1-3 | dense | HER no | 10000 episodes"
  avg_distance: 0.057
  success: {0.20: 0.999, 0.15: 0.978, 0.10: 0.872, 0.05: 0.542}
  # No A1 policy reaches more at 15 cm on the 500 evaluation targets in this scene (solid
  # table): bench/sim/a1_ceiling.cc, docs/reproduction.md. The paper's number lies above it.
  ceiling: {success: {0.15: 0.974}}
