# Written by tools/pipe_student.py; format: docs/policy-bundles.md, depth: docs/depth.md.
name: go2_pipe_student
description: >-
  Depth student distilled by tools/train/student.py (DAgger, 400 iterations, 640000 environment
  steps) from the teacher /work/runs/bundles/teacher-2137-i2482. Depth and proprioception only:
  runs on the robot.
control_hz: 50

joints: [FR_hip_joint, FR_thigh_joint, FR_calf_joint,
         FL_hip_joint, FL_thigh_joint, FL_calf_joint,
         RR_hip_joint, RR_thigh_joint, RR_calf_joint,
         RL_hip_joint, RL_thigh_joint, RL_calf_joint]
default_pose: {hip: 0.0, thigh: 0.8, calf: -1.5}   # rad
kp: 20.0                        # N*m/rad
kd: 0.5                         # N*m*s/rad
command_ranges: {vx: [0.0, 1.0], vy: [-0.3, 0.3], wz: [-1.0, 1.0]}

action:
  from: actor.actions
  scale: {hip: 0.125, thigh: 0.25, calf: 0.25}
  clip: 100.0

depth:
  camera: {width: 424, height: 240, horizontal_fov_deg: 87.0}
  crop: {top: 0, bottom: 8, left: 16, right: 16}
  size: {height: 58, width: 87}
  interpolation: area
  invalid_fill: farthest_neighbour
  clip_m: [0.0, 2.0]
  output_range: [-0.5, 0.5]
  delay_frames: 1

observations:
  - name: proprio               # 49 values
    clip: 100.0
    terms:
      - {type: base_ang_vel, scale: 0.25}        # rad/s
      - {type: projected_gravity}
      - {type: command}                          # vx, vy, wz
      - {type: joint_pos}                        # q - default_pose, rad
      - {type: joint_vel, scale: 0.05}           # rad/s
      - {type: last_action}
      - {type: foot_contact, threshold: 20.0}   # foot force sensor units
  - name: history               # the last 10 proprio frames, oldest first
    clip: 100.0
    history: {length: 10, order: oldest_first, layout: by_frame, init: first_frame}
    terms:
      - {type: base_ang_vel, scale: 0.25}        # rad/s
      - {type: projected_gravity}
      - {type: command}                          # vx, vy, wz
      - {type: joint_pos}                        # q - default_pose, rad
      - {type: joint_vel, scale: 0.05}           # rad/s
      - {type: last_action}
      - {type: foot_contact, threshold: 20.0}   # foot force sensor units

stages:
  - name: encoder               # depth thread: one run per camera frame, at most 10 Hz
    model: encoder.onnx
    rate_hz: 10
    inputs: {depth: depth.image}
  - name: head                  # control loop, every 5th step, on the newest published latent
    model: head.onnx
    rate_hz: 10
    inputs: {latent: encoder.latent, proprio: observation.proprio}
    recurrent: [{input: h_in, output: h_out}]
  - name: actor
    model: actor.onnx
    rate_hz: 50
    inputs: {history: observation.history, depth_out: head.depth_out}
