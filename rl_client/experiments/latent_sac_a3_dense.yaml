# Learning from a latent space (issue "Learning from images, part 2"; the paper's autoencoder
# became a denoiser that erased the cylinder and gave no working agent).
# 1. Before the agent, `reach-agent train` records observation.frames top-view frames from the
#    run's servers (arm at its initial pose, targets drawn from the seed) and trains a deep
#    spatial autoencoder on them with no labels (vision/feature_point_autoencoder.h): three
#    convolutions -> spatial soft-argmax -> 8 feature points -> an MLP decoder that redraws
#    the frame at 40x40. The loss weights pixels unlike the frames' median 50x, so erasing the
#    cylinder costs more than anything else. Kept as RUN/autoencoder.bin.
# 2. The agent (SAC, all six joints, dense reward, no HER) observes [end effector xyz, q1..q6,
#    16 latent features] in training and evaluation; actor and critics never see the
#    target's position. The environment's reward (-d, 1 within the threshold) is computed
#    from the true positions, as for every agent. Tolerance relabelling redraws thresholds,
#    not goals: no position enters what the agent sees.
name: latent_sac_a3_dense
algorithm: sac
reward: dense
action_space: A3
episodes: 12000
num_envs: 16
max_tries: 1
seed: 1
observation:
  source: latent
  frames: 3000
  epochs: 20
  points: 8
  foreground_weight: 50
hyperparameters:
  lr: 1.0e-3
  buffer_size: 20000
  batch_size: 64
  gamma: 0.98
  tau: 0.01
  hidden: [128, 128]
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 80  # five updates per episode, as the default
  entropy_coef: 0.007
  policy_average: 0.002
her:
  strategy: none
  tolerance_fraction: 0.5
  tolerance_scale: 4
curriculum:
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
checkpoint_every: 4000
paper:
  note: "the paper's latent-space agent: no working agent (the autoencoder erased the cylinder)"
