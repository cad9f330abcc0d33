# Pixels to actions, symmetric (issue "Learning from images, part 2"): as
# pixels_sac_a3_dense.yaml, but no network ever sees the target's position. The critics see
# the arm and the frame, through a keypoint encoder of their own trained by the critics' loss;
# the actor's encoder is trained by the actor's loss. Half the episodes (9000): each update
# runs two encoders forward and backward.
# Measured (seed 1, 2-core machine, partly beside the test suite): avg d 0.0194 m, 5 cm 0.982,
# 2 cm 0.628, 766 s (docs/latent.md).
name: pixels_sac_a3_dense_symmetric
algorithm: sac
reward: dense
action_space: A3
episodes: 9000
num_envs: 16
max_tries: 1
seed: 1
observation:
  source: pixels
  critic_sees_target: false  # symmetric: the critics read the frame through their own encoder
  pixel_downsample: 3       # the actor's frame: 40x40 of the camera's 120x120
  channels: [8, 8]
  points: 8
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
  policy_average: 0  # an averaged actor would lag the live encoder
her:
  # Neighbour relabelling (rl/her.h): 4 of 5 samples keep their action and outcome and take the
  # frame (and goal) of the stored episode whose target is nearest that outcome, among 256
  # drawn. Every episode starts from the same pose, so the pair is a real transition; goal
  # relabelling would leave the frame showing another target.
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
checkpoint_every: 6000
paper:
  note: "the paper's SAC on images (SB3 CNN policy, image + joint angles): not satisfactory, it moved slightly toward the cylinder"
