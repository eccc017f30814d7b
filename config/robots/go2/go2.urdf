<?xml version="1.0"?>
<!--
  burrow's Unitree Go2 description: primitive geometry only (boxes, cylinders, spheres), collision
  shapes only (no <visual>, so a MuJoCo import does not get each shape twice). Written for burrow;
  the numbers are published figures read from the files below, which are BSD-3-Clause
  (c) Unitree Robotics. Paths are in the upstream repositories; see docs/robot-model.md.

  [RLG] unitreerobotics/unitree_rl_gym resources/robots/go2/urdf/go2.urdf @ 25877c7e
  [ROS] unitreerobotics/unitree_ros robots/go2_description/urdf/go2_description.urdf @ a3b70cae
        and robots/go2_description/xacro/const.xacro @ d6f13aad
  [MJC] google-deepmind/mujoco_menagerie unitree_go2/go2.xml @ 2ffe3e33
  [UMJ] unitreerobotics/unitree_mujoco unitree_robots/go2/go2.xml @ 4746f6bc
  [EPO] change-every/Extreme-Parkour-Onboard legged_gym/envs/go2/go2_parkour_config.py @ 6f13627
        (as quoted in the project's reference notes, policy_conventions.md section 2.4)

  Numbers and where they come from:
  - link masses, COMs and full inertia tensors (base, hips, thighs, calves, feet): [RLG]
    (identical in [ROS]); total 6.921 + 4 x (0.678 + 1.152 + 0.154 + 0.04) = 15.017 kg. The rotor
    links of [ROS] (12 x 0.089 kg) are left out, as [RLG] does.
  - joint origins, axes (hip about x, thigh and calf about y) and position limits: [RLG], [ROS],
    [MJC] (all three agree).
  - effort / velocity limits: hip and thigh 23.7 N*m, 30.1 rad/s [RLG][ROS][UMJ]; calf 45.43 N*m,
    15.70 rad/s [ROS] (matches the 45.43 knee ctrlrange of [UMJ]/[MJC]; [RLG] and const.xacro
    give 35.55 N*m, 20.07 rad/s, the older figure).
  - collision shapes: trunk box, head cylinder and sphere, hip cylinders, shank cylinders, foot
    spheres (radius 0.022, offset -0.002) from [RLG]/[ROS]; the thigh box is the full-length
    0.213 m box of [MJC] (the 0.11 m box of [RLG] leaves the knee half bare).
  - imu frame: imu_joint of [RLG]/[ROS] (= imu site of [MJC]/[UMJ]).
  - head_camera: ESTIMATE. No source gives the D435 mount of the pipe policy. Position
    0.355 0 0.065 and a 22.5 deg downward pitch (middle of the 20..25 deg range) are the Go2
    head-front D435 mount of [EPO]; a mount on top of the head (0.24 0 0.12, other configs)
    would rise above the ceiling of a 0.19 m radius pipe. Frame convention: x forward, y left, z up
    (ROS camera_link), not the optical frame. Calibrate on the real robot.
-->
<robot name="go2">
  <link name="base">
    <inertial>
      <origin xyz="0.021112 0 -0.005366" rpy="0 0 0"/>
      <mass value="6.921"/>
      <inertia ixx="0.02448" ixy="0.00012166" ixz="0.0014849" iyy="0.098077" iyz="-3.12E-05" izz="0.107"/>
    </inertial>
    <!-- trunk -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3762 0.0935 0.114"/></geometry>
    </collision>
    <!-- head, upper part -->
    <collision>
      <origin xyz="0.285 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.09"/></geometry>
    </collision>
    <!-- head, lower part (chin) -->
    <collision>
      <origin xyz="0.293 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.047"/></geometry>
    </collision>
  </link>

  <!-- FL leg -->
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.1934 0.0465 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="-0.0054 0.00194 -0.000105" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00048" ixy="-3.01E-06" ixz="1.11E-06" iyy="0.000884" iyz="-1.42E-06" izz="0.000596"/>
    </inertial>
    <collision>
      <origin xyz="0 0.08 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.0955 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="3.4907" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="-0.00374 -0.0223 -0.0327" rpy="0 0 0"/>
      <mass value="1.152"/>
      <inertia ixx="0.00584" ixy="8.72E-05" ixz="-0.000289" iyy="0.0058" iyz="0.000808" izz="0.00103"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.83776" effort="45.43" velocity="15.70"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0.00548 -0.000975 -0.115" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="0.00108" ixy="3.4E-07" ixz="1.72E-05" iyy="0.0011" iyz="8.28E-06" izz="3.29E-05"/>
    </inertial>
    <!-- shank, upper part -->
    <collision>
      <origin xyz="0.008 0 -0.06" rpy="0 -0.21 0"/>
      <geometry><cylinder radius="0.012" length="0.12"/></geometry>
    </collision>
    <!-- shank, lower part -->
    <collision>
      <origin xyz="0.02 0 -0.148" rpy="0 0.05 0"/>
      <geometry><cylinder radius="0.011" length="0.065"/></geometry>
    </collision>
  </link>
  <joint name="FL_foot_joint" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="FL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.022"/></geometry>
    </collision>
  </link>

  <!-- FR leg -->
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.1934 -0.0465 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="-0.0054 -0.00194 -0.000105" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00048" ixy="3.01E-06" ixz="1.11E-06" iyy="0.000884" iyz="1.42E-06" izz="0.000596"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.0955 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="3.4907" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="-0.00374 0.0223 -0.0327" rpy="0 0 0"/>
      <mass value="1.152"/>
      <inertia ixx="0.00584" ixy="-8.72E-05" ixz="-0.000289" iyy="0.0058" iyz="-0.000808" izz="0.00103"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.83776" effort="45.43" velocity="15.70"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0.00548 0.000975 -0.115" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="0.00108" ixy="-3.4E-07" ixz="1.72E-05" iyy="0.0011" iyz="-8.28E-06" izz="3.29E-05"/>
    </inertial>
    <!-- shank, upper part -->
    <collision>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry><cylinder radius="0.013" length="0.12"/></geometry>
    </collision>
    <!-- shank, lower part -->
    <collision>
      <origin xyz="0.02 0 -0.148" rpy="0 0.05 0"/>
      <geometry><cylinder radius="0.011" length="0.065"/></geometry>
    </collision>
  </link>
  <joint name="FR_foot_joint" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.022"/></geometry>
    </collision>
  </link>

  <!-- RL leg -->
  <joint name="RL_hip_joint" type="revolute">
    <origin xyz="-0.1934 0.0465 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0.0054 0.00194 -0.000105" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00048" ixy="3.01E-06" ixz="-1.11E-06" iyy="0.000884" iyz="-1.42E-06" izz="0.000596"/>
    </inertial>
    <collision>
      <origin xyz="0 0.08 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.0955 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="4.5379" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="-0.00374 -0.0223 -0.0327" rpy="0 0 0"/>
      <mass value="1.152"/>
      <inertia ixx="0.00584" ixy="8.72E-05" ixz="-0.000289" iyy="0.0058" iyz="0.000808" izz="0.00103"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.83776" effort="45.43" velocity="15.70"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0.00548 -0.000975 -0.115" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="0.00108" ixy="3.4E-07" ixz="1.72E-05" iyy="0.0011" iyz="8.28E-06" izz="3.29E-05"/>
    </inertial>
    <!-- shank, upper part -->
    <collision>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry><cylinder radius="0.013" length="0.12"/></geometry>
    </collision>
    <!-- shank, lower part -->
    <collision>
      <origin xyz="0.02 0 -0.148" rpy="0 0.05 0"/>
      <geometry><cylinder radius="0.011" length="0.065"/></geometry>
    </collision>
  </link>
  <joint name="RL_foot_joint" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <link name="RL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.022"/></geometry>
    </collision>
  </link>

  <!-- RR leg -->
  <joint name="RR_hip_joint" type="revolute">
    <origin xyz="-0.1934 -0.0465 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0.0054 -0.00194 -0.000105" rpy="0 0 0"/>
      <mass value="0.678"/>
      <inertia ixx="0.00048" ixy="-3.01E-06" ixz="-1.11E-06" iyy="0.000884" iyz="1.42E-06" izz="0.000596"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.0955 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="4.5379" effort="23.7" velocity="30.1"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="-0.00374 0.0223 -0.0327" rpy="0 0 0"/>
      <mass value="1.152"/>
      <inertia ixx="0.00584" ixy="-8.72E-05" ixz="-0.000289" iyy="0.0058" iyz="-0.000808" izz="0.00103"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.83776" effort="45.43" velocity="15.70"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0.00548 0.000975 -0.115" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="0.00108" ixy="-3.4E-07" ixz="1.72E-05" iyy="0.0011" iyz="-8.28E-06" izz="3.29E-05"/>
    </inertial>
    <!-- shank, upper part -->
    <collision>
      <origin xyz="0.01 0 -0.06" rpy="0 -0.2 0"/>
      <geometry><cylinder radius="0.013" length="0.12"/></geometry>
    </collision>
    <!-- shank, lower part -->
    <collision>
      <origin xyz="0.02 0 -0.148" rpy="0 0.05 0"/>
      <geometry><cylinder radius="0.011" length="0.065"/></geometry>
    </collision>
  </link>
  <joint name="RR_foot_joint" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="-0.002 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.022"/></geometry>
    </collision>
  </link>

  <!-- sensor frames -->
  <joint name="imu_joint" type="fixed">
    <origin xyz="-0.02557 0 0.04232" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="imu"/>
  </joint>
  <link name="imu"/>
  <joint name="head_camera_joint" type="fixed">
    <origin xyz="0.355 0 0.065" rpy="0 0.3927 0"/>
    <parent link="base"/>
    <child link="head_camera"/>
  </joint>
  <link name="head_camera"/>
</robot>
