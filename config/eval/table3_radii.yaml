# The acceptance table of the pipe teacher and student (issues 11 and 12): the seed paper's Table
# III protocol (16 trials per row, 16 m pipes after a 2 m platform, 0.1 m entrance step, wall
# friction 0.2 static / 0.1 dynamic, 0 or 4 obstacles) at every radius of its curriculum, 0.5 down
# to 0.2 m. Pick the policy with --policy (the default is the deploy config's). Keys: docs/eval.md.
name: table3_radii
description: >-
  The seed paper's Table III protocol at r 0.5, 0.4, 0.3, 0.25 and 0.2 m, with and without
  obstacles: 16 trials per row, 16 m pipes, wall friction 0.2, vx 0.5 m/s with heading hold.
deploy: ../deploy/sim.yaml
mode: lockstep
defaults:
  spawn_jitter: {x: 0.1, y: 0.02}  # m: trials differ (otherwise bit-identical without obstacles)
  world: pipe
  scenario: ../scenarios/pipe.yaml
  length: 16.0
  wall_friction: 0.2
  trials: 16
  seed: 300
  timeout_s: 90
  stuck_s: 10
  command: {vx: 0.5, heading_hold: true}
rows:
  - {name: r0.5, radius: 0.5, obstacles: 0}
  - {name: r0.5_obstacles, radius: 0.5, obstacles: 4}
  - {name: r0.4, radius: 0.4, obstacles: 0}
  - {name: r0.4_obstacles, radius: 0.4, obstacles: 4}
  - {name: r0.3, radius: 0.3, obstacles: 0}
  - {name: r0.3_obstacles, radius: 0.3, obstacles: 4}
  - {name: r0.25, radius: 0.25, obstacles: 0}
  - {name: r0.25_obstacles, radius: 0.25, obstacles: 4}
  - {name: r0.2, radius: 0.2, obstacles: 0}
  - {name: r0.2_obstacles, radius: 0.2, obstacles: 4}
