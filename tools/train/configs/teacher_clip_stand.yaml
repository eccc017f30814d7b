# Stage four of the pipe teacher (docs/training.md, "Negative steps"): stage three's export
# (teacher_narrow.yaml, iteration 634) fine-tuned with each step's reward clipped at 0
# (rewards.only_positive) and 15 % standing episodes, the radius narrowing 0.4 -> 0.2 m over the ten
# levels. About 2.9 s an iteration alone on 2 cores.
#   tools/train/teacher.py export runs/teacher_stage3_run --out runs/teacher_stage3
#   tools/train/teacher.py train --config tools/train/configs/teacher_clip_stand.yaml --out runs/teacher_stage4_run
seed: 13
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
  stand_share: 0.15
curriculum:
  levels: 10
  radius:
  - 0.4
  - 0.2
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
ppo:
  steps_per_iteration: 32
  epochs: 5
  minibatches: 4
  learning_rate: 1.0e-05
  min_learning_rate: 1.0e-06
  max_learning_rate: 0.001
  critic_warmup_iterations: 20
train:
  iterations: 418
  checkpoint_minutes: 4.0
  keep_checkpoints: 3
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
