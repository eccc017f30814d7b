# Written by tools/train/teacher.py export; format: docs/policy-bundles.md, training: docs/training.md.
name: go2_pipe_teacher
description: >-
  Pipe teacher trained by tools/train/teacher.py (stage eight: 296 PPO iterations from stage seven,
  r 0.2 m reached without obstacles and stuck episodes ended, see README.md). Privileged inputs:
  simulation only.
control_hz: 50

joints: [FR_hip_joint, FR_thigh_joint, FR_calf_joint,
         FL_hip_joint, FL_thigh_joint, FL_calf_joint,
         RR_hip_joint, RR_thigh_joint, RR_calf_joint,
         RL_hip_joint, RL_thigh_joint, RL_calf_joint]
default_pose: {hip: 0.0, thigh: 0.8, calf: -1.5}   # rad
kp: 20.0                        # N*m/rad
kd: 0.5                        # N*m*s/rad
command_ranges: {vx: [-1.0, 1.0], vy: [-1.0, 1.0], wz: [-1.0, 1.0]}

action:
  from: actor.actions
  scale: {hip: 0.125, thigh: 0.25, calf: 0.25}
  clip: 100.0

# Simulation only: the privileged terms come from burrow-sim (height scans on this grid, m).
privileged:
  simulation_only: true
  scan_x: [-0.45, -0.3, -0.15, 0.0, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 1.05, 1.2]
  scan_y: [-0.5, -0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5]
  scan_range: 1.0

observations:
  - name: policy                # 49 proprioception values, then the privileged vector
    clip: 100.0
    terms:
      - {type: base_ang_vel, scale: 0.25}        # rad/s
      - {type: projected_gravity}
      - {type: command}                          # vx, vy, wz
      - {type: joint_pos}                        # q - default_pose, rad
      - {type: joint_vel, scale: 0.05}           # rad/s
      - {type: last_action}
      - {type: foot_contact, threshold: 20.0}   # foot force sensor units
      - {type: privileged, quantity: scan_down}
      - {type: privileged, quantity: scan_up}
      - {type: privileged, quantity: base_lin_vel, scale: 2.0}
      - {type: privileged, quantity: friction}
      - {type: privileged, quantity: added_mass, scale: 0.5}
      - {type: privileged, quantity: motor_strength}

stages:
  - name: actor
    model: policy.onnx
    rate_hz: 50
    inputs: {obs: observation.policy}
