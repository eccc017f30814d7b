# Bad robot description for robot_model_test: pose 'stand' leaves out FL_calf_joint.
urdf: ../../../config/robots/go2/go2.urdf
poses:
  stand:
    FR_hip_joint: 0.0
    FR_thigh_joint: 0.67
    FR_calf_joint: -1.3
    FL_hip_joint: 0.0
    FL_thigh_joint: 0.67
    RR_hip_joint: 0.0
    RR_thigh_joint: 0.67
    RR_calf_joint: -1.3
    RL_hip_joint: 0.0
    RL_thigh_joint: 0.67
    RL_calf_joint: -1.3
