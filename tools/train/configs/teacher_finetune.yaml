# Fine-tunes the shipped teacher (config/policies/go2_pipe_teacher) under burrow-controller's joint
# clamp, which tools/train applies since that teacher was trained (env.joint_limit_margin_rad, the
# deploy configs' 0.05 rad): unclamped it crosses r 0.5 and 0.4 m 16/16 in `teacher.py eval`, with
# the clamp 0/16, because its calf targets lean past the extension limit (its README). Same
# physics, rewards, model and curriculum as teacher.yaml; ~2 h on 2 cores. Not run to the end yet:
# checked only that it starts as the shipped teacher (warm start exact, 4/4 at r 0.5 m unclamped
# after the critic's warm-up). Keep critic_warmup_iterations: one actor update on a fresh critic
# (a 1-iteration warm-up in a tiny smoke run) took it to 0/4.
seed: 2
warm_start: config/policies/go2_pipe_teacher
env:
  scenario: config/scenarios/pipe.yaml
  scenario_overrides:
    physics: {timestep: 0.005, solver: cg}     # the blind walker's 0.005 x 4; cg: docs/training.md
    world: {wall_collision: duct}
    robot: {motors: {velocity_limit: 30.0}}    # the torque-speed envelope the Go2 walkers trained with
    pushes: {interval_s: 8.0, max_velocity: 0.5}
    camera: {enabled: false}
  num_worlds: 128
  threads: 2
  episode_length_s: 20.0
  target_speed: [0.4, 0.8]
  randomisation:
    ground_friction: [0.6, 2.0]
    added_base_mass: [0.0, 3.0]
    motor_strength: [0.9, 1.1]
    spawn_yaw: [-0.2, 0.2]
    wall_friction: [0.2, 0.8]              # per episode; the curriculum picks the level's (below)
curriculum: {levels: 10, radius: [0.5, 0.2], obstacles: [0, 4], initial_max_level: 2, up: 0.8, down: 0.4,
             wall_friction: [0.8, 0.2, 4],   # the seed's 0.2 from level 4 on
             entrance_height: [0.0, 0.1, 3]}  # flush, then the seed's 0.1 m step from level 3
rewards:
  weights: {linear_velocity: 1.5, yaw_rate: 0.5, torque: -1.0e-5, torque_change: -1.0e-7,
            joint_acceleration: -2.5e-7, collision: -10.0, centre_line: -0.3,
            lin_vel_z: -1.0, ang_vel_xy: -0.05, orientation: -1.0, action_rate: -0.01, joint_deviation: -0.04}
  scale_by_dt: true
observation:
  privileged_scales: {base_lin_vel: 2.0, added_mass: 0.5}
model: {encoder_hidden: [128, 64], latent: 32, actor_hidden: [512, 256, 128], critic_hidden: [512, 256, 128],
        init_std: 0.2}
ppo: {steps_per_iteration: 32, epochs: 5, minibatches: 4, learning_rate: 1.0e-5, min_learning_rate: 1.0e-6,
      max_learning_rate: 1.0e-3,
      critic_warmup_iterations: 20}
train: {iterations: 1700, checkpoint_minutes: 5.0, torch_threads: 1}
eval: {radii: [0.5, 0.4, 0.3, 0.25, 0.2], obstacles: [0, 4], trials: 16, target_speed: 0.5, episode_length_s: 60.0}
