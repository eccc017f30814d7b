# Deploy config for the real Go2: the controller runs on the robot's companion computer, which
# reaches the robot's motion board over eth0 (192.168.123.x). See docs/deploy-go2.md before use.
# Every key is documented in docs/configuration.md; paths are relative to this file, except
# logging.directory (an absolute path here).
robot_description: ../robots/go2/robot.yaml
policy: ../policies/go2_robot_lab

dds:
  domain: 0              # the Go2 publishes on domain 0
  interface: eth0
  release_sport_mode: true   # never write rt/lowcmd while Unitree's sport mode is active

camera:
  source: v4l2           # D435 depth node, found by name and Z16 format
  device: auto
  width: 424             # 16:9 mode keeps the full ~87 x 58 deg field of view
  height: 240
  fps: 30

joystick:
  source: go2_remote

rates:
  publish_hz: 50        # rt/lowcmd rate; the loop runs at the policy bundle's control_hz
  start_on_state: true  # start each cycle on the first LowState after its nominal time
  max_state_wait_s: 0.005

safety:
  lowstate_timeout_s: 0.05
  depth_stale_s: 0.3
  depth_dead_s: 1.0
  joystick_timeout_s: 0.1
  max_roll_rad: 0.8
  max_pitch_rad: 0.8
  joint_limit_margin_rad: 0.05
  torque_limit_cycles: 10
  damping_kd: 5.0
  max_target_step_rad: 0.05

posture:                 # StandUp / Stand / LieDown outside the policy
  kp: 60.0
  kd: 5.0
  tuck_s: 1.0            # StandUp folds the legs under the body first, then rises
  stand_up_s: 2.0
  stand_s: 0.5
  lie_down_s: 2.0
  walk_exit_s: 0.5

realtime:
  sched_fifo_priority: 80
  cpu: 3
  lock_memory: true

logging:
  directory: /var/log/burrow
  max_file_mb: 256
  max_total_mb: 4096
