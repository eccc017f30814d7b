# Blind Go2 walking policy trained with Isaac Lab (robot_lab), as shipped by rl_sar (Apache-2.0).
# Recipe from rl_sar policy/go2/robot_lab/config.yaml and policy/go2/base.yaml (rl_sar @ e384912);
# see README.md in this folder for provenance. Format: docs/policy-bundles.md.
name: go2_robot_lab
description: >-
  Blind flat/rough-terrain walker (MLP 45-512-256-128-12, ELU). Not a pipe policy: it has no
  depth input and was never trained in pipes.
control_hz: 50                  # dt 0.005 s x decimation 4

joints: [FR_hip_joint, FR_thigh_joint, FR_calf_joint,    # SDK order (robot_lab preserve_order)
         FL_hip_joint, FL_thigh_joint, FL_calf_joint,
         RR_hip_joint, RR_thigh_joint, RR_calf_joint,
         RL_hip_joint, RL_thigh_joint, RL_calf_joint]
default_pose: {hip: 0.0, thigh: 0.8, calf: -1.5}          # rad
kp: 20.0                        # N*m/rad, rl_sar's deploy gain (training used 25)
kd: 0.5                         # N*m*s/rad
command_ranges:                 # training command ranges
  vx: [-1.0, 1.0]               # m/s
  vy: [-1.0, 1.0]               # m/s
  wz: [-1.0, 1.0]               # rad/s

action:
  from: actor.actions
  scale: {hip: 0.125, thigh: 0.25, calf: 0.25}   # q_target = default_pose + scale * action
  clip: 100.0

observations:
  - name: policy
    clip: 100.0
    terms:                      # 45 values
      - {type: base_ang_vel, scale: 0.25}        # rad/s
      - {type: projected_gravity}
      - {type: command}                          # vx, vy, wz
      - {type: joint_pos}                        # q - default_pose, rad
      - {type: joint_vel, scale: 0.05}           # rad/s
      - {type: last_action}

stages:
  - name: actor
    model: policy.onnx
    rate_hz: 50
    inputs:
      obs: observation.policy
