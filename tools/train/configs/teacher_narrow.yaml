# Stage three of the pipe teacher (docs/training.md, "Stage three: narrowing in burrow-eval's
# physics"): the stage-two teacher (teacher_step_first.yaml, 1400 iterations, exported as
# runs/teacher_stage2) fine-tuned with the entrance step at 0.1 m and the seed's wall friction 0.2
# at every level, the radius narrowing 0.5 -> 0.2 m over the ten levels and obstacles only from
# level 6 (r 0.3 m) on, in the physics burrow-eval runs (staves, CG, 0.002 s: no duct, no 5 ms).
#   tools/train/teacher.py export runs/teacher_stage2_run --out runs/teacher_stage2
#   tools/train/teacher.py train --config tools/train/configs/teacher_narrow.yaml --out RUN
# About 2 s an iteration alone on 2 cores (2.5x stage two's). The shipped bundle's README says which
# iteration ships and in which world it trained.
seed: 5
warm_start: runs/teacher_stage2
env:
  scenario: config/scenarios/pipe.yaml
  scenario_overrides:
    physics: {timestep: 0.002, solver: cg}     # burrow-eval's (config/scenarios/pipe.yaml)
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
curriculum: {levels: 10, radius: [0.5, 0.2], obstacles: [0, 4, 6, 9], initial_max_level: 3, up: 0.8, down: 0.4,
             wall_friction: [0.2, 0.2], entrance_height: [0.1, 0.1]}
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
train: {iterations: 634, checkpoint_minutes: 4.0, torch_threads: 1}
eval: {radii: [0.5, 0.4, 0.3, 0.25, 0.2], obstacles: [0, 4], trials: 16, target_speed: 0.5, episode_length_s: 60.0}
