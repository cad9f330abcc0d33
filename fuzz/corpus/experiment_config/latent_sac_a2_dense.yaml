# Learning from a latent space (issue "Learning from images, part 2"; the paper's autoencoder
# became a denoiser that erased the cylinder and gave no working agent).
# 1. Before the agent, `reach-agent train` records observation.frames top-view frames from the
#    run's servers (arm at its initial pose, targets drawn from the seed) and trains a deep
#    spatial autoencoder on them with no labels (vision/feature_point_autoencoder.h): three
#    convolutions -> spatial soft-argmax -> 8 feature points -> an MLP decoder that redraws
#    the frame at 40x40. The loss weights pixels unlike the frames' median 50x, so erasing the
#    cylinder costs more than anything else. Kept as RUN/autoencoder.bin.
# 2. The agent (SAC, joints 1-3 + 5 as in the paper's image rows, dense reward) observes
#    [end effector xyz, q1..q6, 16 latent features] in training and evaluation; actor and
#    critics never see the target's position. The environment's reward (-d, 1 within the
#    threshold) is computed from the true positions, as for every agent. Neighbour
#    relabelling (below) and tolerance relabelling use the replay's stored positions to pair
#    samples and redraw thresholds; no position enters what the networks see.
# Measured (seeds 1/2/3, 2-core machine): avg d 0.0129/0.0130/0.0134 m, 5 cm 0.978/0.982/0.978,
# 2 cm 0.898/0.898/0.886; 76-89 s of agent training after 88 s of autoencoder. Without
# relabelling (her.strategy none): 0.0202/0.0156/0.0271 m. The latent itself holds the
# target to 3-5 mm (a linear read-out fitted afterwards on labelled frames). More in
# docs/latent.md.
name: latent_sac_a2_dense
algorithm: sac
reward: dense
action_space: A2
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
  # Neighbour relabelling (rl/her.h): 4 of 5 samples keep their action and outcome and take the
  # latent (and goal) of the stored episode whose target is nearest that outcome, among 256
  # drawn. Every episode starts from the same pose, so the pair is a real transition; goal
  # relabelling would leave the latent showing another target.
  strategy: neighbour
  k: 4
  candidates: 256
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
