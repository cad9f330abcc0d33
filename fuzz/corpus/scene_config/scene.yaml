# The reaching task scene of the paper (see /work/shared/hollie-facts.md). Units: m, rad, s, kg.
# Every key is checked by reach::sim::loadSceneConfig; unknown keys are errors (typos would
# otherwise silently fall back to defaults).
robot:
  urdf: hollie.urdf            # relative to this file
  tool_frame: ee               # middle-finger point, fixed to link 6
  base_pose:                   # world_from_model: the model frame turned by yaw = pi
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 3.141592653589793]

table:
  # Top box; covers the spawn region x in [-0.44, 0.48], y in [-0.48, 0.44] with >= 0.15 margin.
  # Surface z = 1.0625 (the cylinder's centre then rests at 1.12). The arm base and link 1
  # stand in its cut-out: they do not collide with it. Solid 0.5 m deep: a link that moves
  # 0.17 m in one physics step (20 rad/s at 120 Hz) went through a 5 cm top and ended under
  # it in 11 % of random episodes.
  centre: [0.02, -0.02, 0.8125]
  size: [1.3, 1.3, 0.5]
  rgba: [0.55, 0.40, 0.25, 1.0]

cylinder:
  radius: 0.0275
  length: 0.115
  mass: 0.1
  rgba: [0.0, 0.0, 1.0, 1.0]

spawn:
  whole_table:
    x: [-0.44, 0.48]
    y: [-0.48, 0.44]
    base_centre: [0.017, 0.4]  # resample while closer than base_radius to this point
    base_radius: 0.2
  half_table:
    y: [0.0, 0.44]
    radius: [0.2, 0.46]        # distance from base_centre
  fixed: [0.45, 0.40, 1.12]
  target_z: 1.12               # must equal table surface + cylinder length / 2

physics:
  rate_hz: 240
  timeout_s: 5.0
  gravity: 9.81
  stable_tolerance_m: 0.001    # settled: everything moved less than this ...
  stable_window_s: 0.1         # ... over this long
  servo_gain: 60.0             # 1/s: commanded joint speed = gain * position error, clamped
  max_joint_speed: 20.0        # rad/s, the clamp unless enforce_velocity_limits
  max_joint_acceleration: 300.0  # rad/s^2: speed-up ramp from the measured speed; braking is free
  # The facts' 1 rad/s limits of joints 2, 5, 6 are not enforced by default (the original's
  # Gazebo PID effort controller did not enforce them either; honouring them makes every
  # episode seconds long). true clamps each joint to its URDF velocity instead.
  enforce_velocity_limits: false
  # Gravity and inertia feed-forward torques: the motor rows then only correct residuals,
  # so free motion tracks within 2 mrad on few solver iterations.
  servo_feed_forward: true
  solver_iterations: 10        # while an arm link is near the table (contacts)
  free_solver_iterations: 3    # while no arm-table contact point exists
  # A servo pressing into the table stalls: in contact, once the summed joint error has not
  # dropped by contact_stall_progress (rad) for contact_stall_s, every joint holds its pose.
  contact_stall_s: 0.05
  contact_stall_progress: 0.001
  limits:                      # what a session may ask for
    min_rate_hz: 60
    max_rate_hz: 2000
    max_timeout_s: 30

camera:
  # Top view of the paper: rows run toward -x, columns toward -y.
  width: 120
  height: 120
  fov_y: 0.52
  eye: [0.0, 0.0, 3.0]
  look_at: [0.0, 0.0, 0.0]
  up: [1.0, 0.0, 0.0]
  near: 0.05
  far: 10.0
  max_width: 1024
  max_height: 1024
