# The teacher pipeline end to end in well under 3 minutes on 2 cores (the test's configuration):
# few worlds, short rollouts, small critic; the same physics, rewards and curriculum as teacher.yaml.
seed: 3
env:
  scenario: config/scenarios/pipe.yaml
  scenario_overrides:
    physics: {timestep: 0.005, solver: cg}
    world: {wall_collision: duct}
    robot: {motors: {velocity_limit: 30.0}}
    pushes: {interval_s: 2.0, max_velocity: 0.5}
    camera: {enabled: false}
  num_worlds: 8
  threads: 2
  episode_length_s: 1.0
  target_speed: [0.4, 0.8]
  randomisation:
    ground_friction: [0.6, 2.0]
    added_base_mass: [0.0, 3.0]
    motor_strength: [0.9, 1.1]
    spawn_yaw: [-0.2, 0.2]
    wall_friction: [0.2, 0.8]              # per episode; the curriculum picks the level's (below)
curriculum: {levels: 4, radius: [0.5, 0.2], obstacles: [0, 4], initial_max_level: 3,
             wall_friction: [0.8, 0.2, 2], entrance_height: [0.0, 0.1, 2]}
rewards:
  weights: {linear_velocity: 1.5, yaw_rate: 0.5, torque: -1.0e-5, torque_change: -1.0e-7,
            joint_acceleration: -2.5e-7, collision: -10.0, centre_line: -0.3,
            lin_vel_z: -1.0, ang_vel_xy: -0.05, orientation: -1.0, action_rate: -0.01, joint_deviation: -0.04}
observation:
  privileged_scales: {base_lin_vel: 2.0, added_mass: 0.5}
model: {critic_hidden: [64, 64]}
ppo: {steps_per_iteration: 16, epochs: 2, minibatches: 2, learning_rate: 1.0e-5, critic_warmup_iterations: 1}
train: {iterations: 6, checkpoint_minutes: 5.0}
eval: {radii: [0.4], obstacles: [0], trials: 2, episode_length_s: 2.0}
