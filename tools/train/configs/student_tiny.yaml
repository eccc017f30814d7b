# The distillation pipeline end to end in well under 3 minutes on 2 cores (the tests' configuration):
# few worlds, short sequences, a small buffer; the teacher's physics, rewards and curriculum.
seed: 5
env:
  num_worlds: 4
  threads: 2
  episode_length_s: 1.0
  camera: {width: 106, height: 60}
  frame_drop: 0.1
  randomisation:
    camera_position_jitter: 0.01
    camera_pitch: [-0.05, 0.05]
    camera_noise_per_m2: [0.0, 0.02]
dagger: {steps_per_iteration: 20, beta_iterations: 4, buffer_sequences: 16, updates: 2, batch_sequences: 4,
         learning_rate: 1.0e-3, latent_weight: 0.1}
train: {iterations: 6, checkpoint_minutes: 5.0}
eval: {radii: [0.4], obstacles: [0], trials: 2, episode_length_s: 2.0}
