# Go2 robot description for burrow: the URDF (joint names, limits, masses) and named nominal poses.
# Poses are joint angles in rad, keyed by joint name; every pose names all 12 actuated joints.
#
# lie_down and stand are the targets of unitree_sdk2 example/go2/go2_stand_example.cpp (@ 21d0a3b),
# as tabulated in the reference notes go2_dds_interface.md section 4.3:
#   lie_down = _targetPos_1 (legs folded, rear hips splayed by 0.2 rad), stand = _targetPos_2.
# tuck is the folded pose unitree_rl_lab's Go2 deploy config stands up through (FixStand's second
# key pose, the same notes): legs folded straight under the body, every hip at 0, so the feet are
# under the hips before they bear the weight (docs/safety.md, StandUp).
urdf: go2.urdf

poses:
  lie_down:
    FR_hip_joint: 0.0
    FR_thigh_joint: 1.36
    FR_calf_joint: -2.65
    FL_hip_joint: 0.0
    FL_thigh_joint: 1.36
    FL_calf_joint: -2.65
    RR_hip_joint: -0.2
    RR_thigh_joint: 1.36
    RR_calf_joint: -2.65
    RL_hip_joint: 0.2
    RL_thigh_joint: 1.36
    RL_calf_joint: -2.65
  tuck:
    FR_hip_joint: 0.0
    FR_thigh_joint: 1.36
    FR_calf_joint: -2.65
    FL_hip_joint: 0.0
    FL_thigh_joint: 1.36
    FL_calf_joint: -2.65
    RR_hip_joint: 0.0
    RR_thigh_joint: 1.36
    RR_calf_joint: -2.65
    RL_hip_joint: 0.0
    RL_thigh_joint: 1.36
    RL_calf_joint: -2.65
  stand:
    FR_hip_joint: 0.0
    FR_thigh_joint: 0.67
    FR_calf_joint: -1.3
    FL_hip_joint: 0.0
    FL_thigh_joint: 0.67
    FL_calf_joint: -1.3
    RR_hip_joint: 0.0
    RR_thigh_joint: 0.67
    RR_calf_joint: -1.3
    RL_hip_joint: 0.0
    RL_thigh_joint: 0.67
    RL_calf_joint: -1.3
