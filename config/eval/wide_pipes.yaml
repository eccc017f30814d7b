# Wider pipes than the paper's, where a blind walker with a centring law has a chance: radius
# 0.4-0.6 m, 10 m long, wall friction 0.6 and the paper's 0.2, and a flush entrance (no 0.1 m step
# up into the pipe: the bundled blind walker falls on that step at every radius, which would hide
# how it walks in the curved pipe itself). Keys: docs/eval.md.
name: wide_pipes
description: >-
  Wide pipes (r 0.4-0.6 m, 10 m) at wall friction 0.6 and 0.2, command vx 0.5 m/s with heading
  hold and a ground-truth centring law, flush entrance.
deploy: ../deploy/sim.yaml
mode: lockstep
defaults:
  spawn_jitter: {x: 0.1, y: 0.02}  # m: trials differ (otherwise bit-identical without obstacles)
  world: pipe
  scenario: ../scenarios/pipe.yaml
  length: 10.0
  entrance_height: 0.0
  obstacles: 0
  trials: 4
  seed: 200
  timeout_s: 60
  stuck_s: 8
  command: {vx: 0.5, heading_hold: true, centering_gain: 1.0}
rows:
  - {name: r0.6_f0.6, radius: 0.6, wall_friction: 0.6}
  - {name: r0.5_f0.6, radius: 0.5, wall_friction: 0.6}
  - {name: r0.4_f0.6, radius: 0.4, wall_friction: 0.6}
  - {name: r0.5_f0.2, radius: 0.5, wall_friction: 0.2}
  - {name: r0.4_f0.2, radius: 0.4, wall_friction: 0.2}
