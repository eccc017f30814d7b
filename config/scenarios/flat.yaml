# Flat floor, Go2 standing at the origin. Keys: docs/sim.md.
seed: 1
physics:
  timestep: 0.002
robot:
  description: ../robots/go2/robot.yaml
  spawn_pose: stand
  joints: {armature: 0.01, damping: 0.0, frictionloss: 0.0}
  motors: {torque_limit: 23.5}
world:
  type: flat
  friction: 0.8
camera:
  width: 424
  height: 240
  hfov_deg: 87
  vfov_deg: 58
  rate_hz: 10
  min_range: 0.11
  max_range: 10.0
