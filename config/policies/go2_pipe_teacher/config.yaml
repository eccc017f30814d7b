# Stage eight of the pipe teacher, as run (resolved; the repository's form is
# tools/train/configs/teacher_stuck.yaml, which extends teacher_overspeed.yaml): `warm_start` is stage
# three's export, `initial_weights` stage seven's run (its iteration 609, the bundle shipped before
# this one); the run was set to 500 iterations, stopped at 389, and its iteration 296 is this bundle.
seed: 20
warm_start: runs/teacher_stage3
env:
  scenario: config/scenarios/pipe.yaml
  scenario_overrides:
    physics:
      timestep: 0.002
      solver: cg
    robot:
      motors:
        velocity_limit: 30.0
      spawn_jitter:
        x: 0.1
        y: 0.02
    pushes:
      interval_s: 8.0
      max_velocity: 0.5
    camera:
      enabled: false
  num_worlds: 128
  threads: 2
  episode_length_s: 20.0
  target_speed:
  - 0.4
  - 0.8
  stand_share: 0.15
  settle:
    share: 0.8
    seconds:
    - 1.0
    - 2.0
    kp: 60.0
    kd: 5.0
  command_accel: 1.0
  stuck:
    seconds: 4.0
    distance: 0.1
  heading: 0.0
  randomisation:
    ground_friction:
    - 0.6
    - 2.0
    added_base_mass:
    - 0.0
    - 3.0
    motor_strength:
    - 0.9
    - 1.1
    spawn_yaw:
    - -0.2
    - 0.2
    wall_friction:
    - 0.2
    - 0.8
  scan_x:
  - -0.45
  - -0.3
  - -0.15
  - 0.0
  - 0.15
  - 0.3
  - 0.45
  - 0.6
  - 0.75
  - 0.9
  - 1.05
  - 1.2
  scan_y:
  - -0.5
  - -0.4
  - -0.3
  - -0.2
  - -0.1
  - 0.0
  - 0.1
  - 0.2
  - 0.3
  - 0.4
  - 0.5
  scan_range: 1.0
  joint_limit_margin_rad: 0.05
curriculum:
  levels: 10
  radius:
  - 0.5
  - 0.2
  - 0
  - 6
  obstacles:
  - 0
  - 4
  - 6
  - 9
  initial_max_level: 4
  up: 0.8
  down: 0.4
  wall_friction:
  - 0.2
  - 0.2
  wall_friction_band: 0.05
  entrance_height:
  - 0.1
  - 0.1
rewards:
  weights:
    linear_velocity: 1.5
    yaw_rate: 0.5
    torque: -1.0e-05
    torque_change: -1.0e-07
    joint_acceleration: -2.5e-07
    collision: -10.0
    centre_line: -0.3
    lin_vel_z: -1.0
    ang_vel_xy: -0.05
    orientation: -1.0
    action_rate: -0.01
    joint_deviation: -0.04
    overspeed: -2.0
  scale_by_dt: true
  only_positive: true
observation:
  privileged_scales:
    base_lin_vel: 2.0
    added_mass: 0.5
model:
  encoder_hidden:
  - 128
  - 64
  latent: 32
  actor_hidden:
  - 512
  - 256
  - 128
  critic_hidden:
  - 512
  - 256
  - 128
  init_std: 0.2
  warm_start: true
  initial_weights: runs/teacher_stage7_run
ppo:
  steps_per_iteration: 32
  epochs: 5
  minibatches: 4
  clip: 0.2
  gamma: 0.99
  lam: 0.95
  learning_rate: 1.0e-05
  schedule: adaptive
  desired_kl: 0.01
  min_learning_rate: 1.0e-06
  max_learning_rate: 0.001
  value_coef: 1.0
  entropy_coef: 0.0
  max_grad_norm: 1.0
  critic_warmup_iterations: 20
train:
  iterations: 296
  checkpoint_minutes: 3.0
  keep_checkpoints: 1000
  torch_threads: 1
eval:
  radii:
  - 0.5
  - 0.4
  - 0.3
  - 0.25
  - 0.2
  obstacles:
  - 0
  - 4
  trials: 16
  target_speed: 0.5
  episode_length_s: 60.0
  wall_friction: 0.2
  spawn_yaw: 0.02
  spawn_jitter:
  - 0.1
  - 0.02
  settle_s: 1.5
  command_accel: 1.0
