# Paper row: SAC | joints 1-3,5 | sparse | HER no | 4000 episodes
# Paper result: avg d 0.029 m; success at 20/15/10/7/5/3 cm: - / - / 0.966 / 0.932 / 0.866 / 0.600
name: sac_a2_sparse_noher
algorithm: sac
reward: sparse
action_space: A2
episodes: 4000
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
  # 20 updates per episode, not Reach's usual five: without HER a sparse 4000-episode run
  # has few successes to learn from; measured with the averaged actor, seeds 1/2/3: avg d
  # 0.035/0.041/0.046 m at five, 0.023/0.032/0.044 at 20, 0.048/0.044/0.091 at 40.
  gradient_steps: 320
  entropy_coef: 0.007
  policy_average: 0.002  # Reach's recipe: deterministic actions from the averaged actor
  refine_iterations: 3  # Reach's recipe: final actions refined on the replay (rl/local_refiner.h)
  refine_restart: true  # Reach's recipe: also from the replay's best outcome (rl/local_refiner.h)
  # Models of reaches that met no table only, through the nearest neighbour's outcome
  # (rl/local_refiner.h; the default's). Evaluation only here (no refined exploration), on the
  # same checkpoints, seeds 1/2/3: avg d 0.019/0.029/0.010 -> 0.018/0.018/0.012 m, 5 cm
  # 0.916/0.850/0.982 -> 0.936/0.952/0.944 (seed 2 was below the paper's 0.866); on unseen
  # targets (eval --seed 20261221) 5 cm 0.914/0.838/0.986 -> 0.912/0.968/0.968.
  refine_contact_free: true
  refine_anchor: true
her:
  strategy: none
  # Reach's recipe: tolerance relabelling (rl/her.h). Not hindsight: the looser thresholds
  # are drawn independently of what the episode achieved, and no achieved goal ever
  # becomes a desired one, so the row stays a no-HER row.
  tolerance_fraction: 0.5
  tolerance_scale: 4
curriculum:
  # Evaluation-based scheduling (the custom TD3's, on 40 noise-free episodes every 160
  # steps, lower at 75 %): the paper's 15-in-a-row rule stalls at 2-3 cm. Every 160 steps,
  # not 500: in 4000-5000 episodes the threshold could otherwise fall only to 7-9 cm.
  type: evaluation
  start: 0.20
  every_steps: 160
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
  note: "SAC | joints 1-3,5 | sparse | HER no | 4000 episodes"
  avg_distance: 0.029
  success: {0.10: 0.966, 0.07: 0.932, 0.05: 0.866, 0.03: 0.600}
