# The depth student's robustness rows (issue 12): the table3_radii protocol at the radii where the
# student crosses, with the depth noise doubled (stddev k Z^2 with k = 0.04, twice the top of its
# training range 0-0.02) and with 10 % of the camera's frames never published. Run it with
# --policy config/policies/go2_pipe_student (the default is the deploy config's). Keys: docs/eval.md.
name: student_robustness
description: >-
  Depth student robustness: r 0.5 and 0.4 m, 16 m pipes, wall friction 0.2, 16 trials per row,
  with depth noise doubled (k 0.04) and with 10 % of the depth frames dropped.
deploy: ../deploy/sim.yaml
mode: lockstep
defaults:
  spawn_jitter: {x: 0.1, y: 0.02}  # m: trials differ (otherwise bit-identical without obstacles)
  world: pipe
  scenario: ../scenarios/pipe.yaml
  length: 16.0
  wall_friction: 0.2
  obstacles: 0
  trials: 16
  seed: 300
  timeout_s: 90
  stuck_s: 10
  command: {vx: 0.5, heading_hold: true}
rows:
  - {name: r0.5_noise_x2, radius: 0.5, camera_noise: 0.04}
  - {name: r0.5_drop_10pct, radius: 0.5, frame_drop: 0.1}
  - {name: r0.4_noise_x2, radius: 0.4, camera_noise: 0.04}
  - {name: r0.4_drop_10pct, radius: 0.4, frame_drop: 0.1}
