# The seed paper's Table III protocol: 18 m sub-terrain (2 m platform + 16 m pipe), radii 0.3 and
# 0.2 m, with and without obstacles, wall friction 0.2 (static) / 0.1, 16 trials per row.
# Paper (final policy): r 0.3 100 % in 18.74 s; r 0.2 100 % in 22.74 s; r 0.2 with obstacles
# 93.75 % in 25.32 s. Keys: docs/eval.md.
name: paper_table3
description: >-
  The seed paper's Table III protocol (16 trials per row, 16 m pipes after a 2 m platform,
  wall friction 0.2, up to 4 obstacles).
deploy: ../deploy/sim.yaml
mode: lockstep
defaults:
  spawn_jitter: {x: 0.1, y: 0.02}  # m: trials differ (otherwise bit-identical without obstacles)
  world: pipe
  scenario: ../scenarios/pipe.yaml
  length: 16.0
  wall_friction: 0.2
  trials: 16
  seed: 100
  timeout_s: 90
  stuck_s: 10
  command: {vx: 0.5, heading_hold: true}
rows:
  - {name: r0.3, radius: 0.3, obstacles: 0}
  - {name: r0.3_obstacles, radius: 0.3, obstacles: 4}
  - {name: r0.2, radius: 0.2, obstacles: 0}
  - {name: r0.2_obstacles, radius: 0.2, obstacles: 4}
