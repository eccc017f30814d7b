# The README's first command (scripts/demo.sh): the best policy burrow ships, where it walks and in
# the widest pipe, three trials each and one video; about a minute on 2 cores.
# Keys: docs/eval.md. The bundled policy is the blind go2_robot_lab walker, not a pipe policy.
name: demo
description: >-
  Demo: a flat walk to a finish line 5 m ahead (which the bundled blind walker
  handles with heading hold) and one short wide pipe with a flush entrance and grippy walls (which
  it crosses with the ground-truth centring law; it is not a pipe policy and fails in narrower,
  slippery pipes).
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
  - name: pipe_r0.5_3m
    world: pipe
    scenario: ../scenarios/pipe.yaml
    radius: 0.5
    length: 3.0
    entrance_height: 0.0
    wall_friction: 0.6
    obstacles: 0
    command: {vx: 0.5, heading_hold: true, centering_gain: 1.0}
    video: true
