# The README's first command (scripts/demo.sh): the policies burrow ships, three trials each and
# one video; under a minute on 2 cores. Keys: docs/eval.md. The robot's default policy (deploy
# configs) is still the blind go2_robot_lab walker; the pipe rows run burrow's depth student (on
# the robot's sensors) and, for comparison, its simulation-only teacher.
name: demo
description: >-
  Demo: the bundled blind walker on flat ground to a finish line 5 m ahead (with heading hold),
  then burrow's pipe policies through the seed paper's pipe (16 m, 0.1 m entrance step, wall
  friction 0.2, r 0.5 m): the depth student, which sees what the robot's D435 sees, and the
  pipe teacher (privileged height scans from the simulator, so simulation only; the student was
  distilled from its predecessor).
deploy: ../deploy/sim.yaml
mode: lockstep
defaults:
  spawn_jitter: {x: 0.1, y: 0.02}  # m: trials differ (otherwise bit-identical without obstacles)
  trials: 3
  seed: 1
  timeout_s: 30
  stuck_s: 5
  command: {vx: 0.5, heading_hold: true}
rows:
  - name: flat_5m
    world: flat
    scenario: ../scenarios/flat.yaml
    finish_x: 5.0
    floor_friction: 0.8
  - name: seed_pipe_r0.5_student
    world: pipe
    scenario: ../scenarios/pipe.yaml
    policy: ../policies/go2_pipe_student
    radius: 0.5
    length: 16.0
    wall_friction: 0.2
    obstacles: 0
    timeout_s: 60
    stuck_s: 10
    video: true
  - name: seed_pipe_r0.5_teacher
    world: pipe
    scenario: ../scenarios/pipe.yaml
    policy: ../policies/go2_pipe_teacher
    radius: 0.5
    length: 16.0
    wall_friction: 0.2
    obstacles: 0
    timeout_s: 60
    stuck_s: 10
