# Deploy config for the simulator (burrow-sim) on this machine: loopback, no sport mode to release.
# Used by the tests and the demo. Every key is documented in docs/configuration.md; paths are
# relative to this file, except logging.directory (relative to the working directory).
robot_description: ../robots/go2/robot.yaml
policy: ../policies/go2_robot_lab

dds:
  domain: 1              # tests and burrow-eval override this per trial
  interface: lo
  release_sport_mode: false

camera:
  source: dds            # depth frames from burrow-sim's simulated D435
  width: 424
  height: 240
  fps: 30

joystick:
  source: go2_remote     # burrow-sim publishes a scripted Go2 remote on rt/wirelesscontroller
  heading_hold: true     # the blind walker drifts left when told to go straight; hold the IMU yaw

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
  # privileged_stale_s (default 0.1): only for simulation-only policies with privileged terms

posture:                 # StandUp / Stand / LieDown outside the policy
  kp: 60.0
  kd: 5.0
  tuck_s: 1.0            # StandUp folds the legs under the body first, then rises
  stand_up_s: 2.0
  stand_s: 0.5
  lie_down_s: 2.0
  walk_exit_s: 0.5

realtime:
  sched_fifo_priority: 0
  cpu: -1
  lock_memory: false

logging:
  directory: logs
  max_file_mb: 64
  max_total_mb: 512
