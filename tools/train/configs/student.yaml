# The full distillation run (issue 12), sized for < 2.5 h on this 2-core machine (docs/training.md,
# "Student", has the numbers). Physics, rewards, domain randomisation and curriculum levels are the
# teacher run's own (its config.yaml); this adds the camera and its randomisation.
seed: 2
env:
  num_worlds: 32
  threads: 2
  episode_length_s: 20.0
  camera: {width: 212, height: 120}      # half the robot's 424 x 240 (crop scaled alike)
  frame_drop: 0.05                       # a fresh frame never reaches the student
  randomisation:
    camera_position_jitter: 0.01         # m, per axis, per episode
    camera_pitch: [-0.05, 0.05]          # rad (+-3 deg) about the mount's 22.5 deg
    camera_noise_per_m2: [0.0, 0.02]     # stddev k Z^2: 0.02 is 8 cm at 2 m
curriculum: {initial_max_level: 2}      # the teacher's own start; levels then move with the episodes
dagger: {steps_per_iteration: 50, beta_start: 1.0, beta_end: 0.0, beta_iterations: 150,
         buffer_sequences: 1024, updates: 8, batch_sequences: 16, learning_rate: 5.0e-4,
         latent_weight: 0.1, max_grad_norm: 1.0}
train: {iterations: 400, checkpoint_minutes: 5.0, keep_checkpoints: 2, torch_threads: 1}
eval: {radii: [0.5, 0.4, 0.3, 0.25, 0.2], obstacles: [0, 4], trials: 16, target_speed: 0.5,
       episode_length_s: 60.0, wall_friction: 0.2}
