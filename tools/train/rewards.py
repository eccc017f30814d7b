"""The teacher's reward: the seed's terms, read raw from the batch environment (docs/sim.md, "Reward
terms"), plus regularisers computed here from the same step's arrays. Every term is unweighted
here; the config's `rewards.weights` give sign and size (costs have negative weights), and with
`scale_by_dt` the weighted sum is multiplied by the control period, as legged_gym-family trainers
do, so the weights read per second. docs/training.md lists every term with its weight.
"""

import numpy as np

from .policy_io import projected_gravity

# Raw terms of the batch environment, in its order (env.reward_names).
ENV_TERMS = ["linear_velocity", "yaw_rate", "torque", "torque_change", "joint_acceleration", "collision",
             "centre_line"]
# Regularisers computed here.
EXTRA_TERMS = ["lin_vel_z", "ang_vel_xy", "orientation", "action_rate", "joint_deviation", "overspeed"]
TERMS = ENV_TERMS + EXTRA_TERMS
# Standing episodes (target speed 0), where the env's linear_velocity, min(v, s) / (s + 1e-5), is
# ill-conditioned: exp(-|v_xy|^2 / sigma) instead, 1 standing still, as the yaw_rate term's form.
STANDING_SIGMA = 0.25  # (m/s)^2


class Reward:
    def __init__(self, weights, scale_by_dt, control_period, default_pose_sdk, only_positive=False):
        unknown = sorted(set(weights) - set(TERMS))
        if unknown:
            raise ValueError(f"rewards.weights: unknown term(s) {unknown} (known: {TERMS})")
        self.weights = np.array([float(weights.get(t, 0.0)) for t in TERMS])
        self.factor = control_period if scale_by_dt else 1.0
        self.default_pose_sdk = np.asarray(default_pose_sdk, np.float64)
        self.only_positive = bool(only_positive)

    def terms(self, env, action, previous_action):
        """[N, len(TERMS)] float64 raw terms after a step; actions are the clipped raw policy actions."""
        env_terms = env.rewards.astype(np.float64)
        lin_vel = env.base_lin_vel.astype(np.float64)
        standing = env.target_speed == 0
        if standing.any():
            speed_squared = np.sum(lin_vel[standing, :2] ** 2, axis=1)
            env_terms[standing, ENV_TERMS.index("linear_velocity")] = np.exp(-speed_squared / STANDING_SIGMA)
        gyro = env.imu_gyroscope.astype(np.float64)
        gravity = projected_gravity(env.imu_quaternion)
        extra = np.stack([
            lin_vel[:, 2] ** 2,                                               # lin_vel_z, (m/s)^2
            gyro[:, 0] ** 2 + gyro[:, 1] ** 2,                                # ang_vel_xy, (rad/s)^2
            gravity[:, 0] ** 2 + gravity[:, 1] ** 2,                          # orientation: tilt, -
            np.sum((action.astype(np.float64) - previous_action) ** 2, axis=1),  # action_rate
            np.sum((env.q.astype(np.float64) - self.default_pose_sdk) ** 2, axis=1),  # joint_deviation, rad^2
            # overspeed, (m/s)^2: linear_velocity saturates at the command, so without this a policy
            # told 0.5 m/s may run at 1 and meet the entrance step at that speed
            np.maximum(lin_vel[:, 0] - env.target_speed.astype(np.float64), 0.0) ** 2,
        ], axis=1)
        return np.concatenate([env_terms, extra], axis=1)

    def total(self, terms):
        """Per-world reward of one step from terms(); with only_positive never below 0, so that ending
        an episode by falling never pays more than living on (the fall itself is terminal)."""
        total = self.factor * (terms @ self.weights)
        return np.maximum(total, 0.0) if self.only_positive else total
