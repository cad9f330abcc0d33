# Pixels to actions (issue "Learning from images, part 2"; the paper's SAC with
# Stable-Baselines3's CNN policy "moved slightly in the direction of the cylinder").
# The actor sees the episode's first top-view frame (block means of 3x3 pixels: 40x40 RGB) and
# [end effector xyz, q1..q6], in training and in evaluation; a keypoint encoder (nn/
# keypoint_encoder.h: 3x3 convolutions 3 -> 8 at stride 2, 8 -> 8, 8 -> 8 heat maps, spatial
# soft-argmax to 8 points) feeds its MLP and is trained end to end by the actor's loss, from
# random weights, with no labels and no pre-training. The critics are asymmetric: they see the
# target's position (and the arm) in training only; evaluation runs the actor alone.
# SAC on all six joints, dense reward, 18000 one-step episodes.
name: pixels_sac_a3_dense
algorithm: sac
reward: dense
action_space: A3
episodes: 18000
num_envs: 16
max_tries: 1
seed: 1
observation:
  source: pixels
  critic_sees_target: true  # asymmetric: the critics see the target in training, never the actor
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
