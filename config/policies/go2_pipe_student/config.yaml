seed: 2
teacher: config/policies/go2_pipe_teacher
env:
  num_worlds: 32
  threads: 2
  episode_length_s: 20.0
  joint_limit_margin_rad: 0.05
  camera:
    width: 212
    height: 120
  frame_drop: 0.05
  scenario_overrides: {}
  randomisation:
    camera_position_jitter: 0.01
    camera_pitch:
    - -0.05
    - 0.05
    camera_noise_per_m2:
    - 0.0
    - 0.02
curriculum:
  initial_max_level: 2
dagger:
  steps_per_iteration: 50
  beta_start: 1.0
  beta_end: 0.0
  beta_iterations: 150
  buffer_sequences: 1024
  updates: 8
  batch_sequences: 16
  learning_rate: 0.0005
  latent_weight: 0.1
  max_grad_norm: 1.0
train:
  iterations: 400
  checkpoint_minutes: 5.0
  keep_checkpoints: 2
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
