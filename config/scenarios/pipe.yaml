# The seed paper's pipe sub-terrain: 2 m x 4 m platform, 16 m pipe of radius 0.4 m with its inner
# bottom 0.1 m above the platform, wall friction 0.2 / 0.1, four obstacles placed by the seed.
# Keys: docs/sim.md.
seed: 7
physics:
  timestep: 0.002
robot:
  description: ../robots/go2/robot.yaml
  spawn_pose: stand
  joints: {armature: 0.01, damping: 0.0, frictionloss: 0.0}
  motors: {torque_limit: 23.5}
world:
  type: pipe
  radius: 0.4
  length: 16.0
  platform_length: 2.0
  platform_width: 4.0
  entrance_height: 0.1
  wall_thickness: 0.1
  max_chord_error: 0.002
  friction_static: 0.2
  friction_dynamic: 0.1
  platform_friction: 0.8
  obstacles:
    count: 4
    height: [0.1, 0.3]
    length: [0.2, 0.5]
    width: 0.1
camera:
  width: 424
  height: 240
  hfov_deg: 87
  vfov_deg: 58
  rate_hz: 10
  min_range: 0.11
  max_range: 10.0
  noise_per_m2: 0.0
