# Stage two of the shipped pipe teacher (config/policies/go2_pipe_teacher; docs/training.md, "The
# clamp-safe teacher"): the entrance step and the seed's wall friction first, at r 0.5 m, and only
# then the narrowing. Levels 0-3 are all r 0.5 m with the step 0 / 0.03 / 0.07 / 0.1 m and the wall
# friction 0.8 / 0.6 / 0.4 / 0.2; from level 3 on the step is 0.1 m and the friction 0.2, and levels
# 4-9 narrow 0.45 -> 0.2 m with 1 -> 4 obstacles. teacher.yaml's curriculum narrowed the pipe while
# the step grew and stalled at its level 3 (r 0.4 m with the full step) under the joint clamp.
# Warm start: stage one, teacher.yaml stopped at iteration 1197 and exported:
#   tools/train/teacher.py train --config tools/train/configs/teacher.yaml --out runs/teacher_stage1_run --stop-at 1197
#   tools/train/teacher.py export runs/teacher_stage1_run --out runs/teacher_stage1
# then this file: 1400 iterations, ~40 min alone on 2 cores (2600 were worse: docs/training.md).
seed: 3
warm_start: runs/teacher_stage1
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
curriculum: {levels: 10, radius: [0.5, 0.2, 3, 9], obstacles: [0, 4, 3, 9], initial_max_level: 2, up: 0.8, down: 0.4,
             wall_friction: [0.8, 0.2, 3],
             entrance_height: [0.0, 0.1, 3]}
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
train: {iterations: 1400, checkpoint_minutes: 5.0, torch_threads: 1}
eval: {radii: [0.5, 0.4, 0.3, 0.25, 0.2], obstacles: [0, 4], trials: 16, target_speed: 0.5, episode_length_s: 60.0}
