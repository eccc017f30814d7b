# The seed paper's real-robot pipe tests: radius 0.242, 0.217 and 0.192 m, 2-3 m long (paper's
# real-robot mean speeds 0.176, 0.150 and 0.111 m/s), a slow forward command. Keys: docs/eval.md.
name: real_pipes
description: >-
  Real-pipe-like settings: the paper's real-robot radii (0.242, 0.217, 0.192 m) over 2-3 m,
  wall friction 0.2, command vx 0.3 m/s with heading hold.
deploy: ../deploy/sim.yaml
mode: lockstep
defaults:
  spawn_jitter: {x: 0.1, y: 0.02}  # m: trials differ (otherwise bit-identical without obstacles)
  world: pipe
  scenario: ../scenarios/pipe.yaml
  wall_friction: 0.2
  obstacles: 0
  trials: 4
  seed: 300
  timeout_s: 60
  stuck_s: 8
  command: {vx: 0.3, heading_hold: true}
rows:
  - {name: r0.242_3m, radius: 0.242, length: 3.0}
  - {name: r0.217_2.5m, radius: 0.217, length: 2.5}
  - {name: r0.192_2m, radius: 0.192, length: 2.0}
