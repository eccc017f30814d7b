#!/usr/bin/python3
"""The reward's total: weights x terms x control period, and with rewards.only_positive clipped at 0
per step (legged_gym's only_positive_rewards), so a fall that ends the costs never pays; the
overspeed term, zero up to the command and quadratic past it.

Usage: test_rewards.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import types
import unittest

import numpy as np

import support  # noqa: F401 (arguments, paths)
from train.rewards import TERMS, Reward

WEIGHTS = {"linear_velocity": 1.5, "collision": -10.0}


def terms(linear_velocity, collision):
    out = np.zeros((len(linear_velocity), len(TERMS)))
    out[:, TERMS.index("linear_velocity")] = linear_velocity
    out[:, TERMS.index("collision")] = collision
    return out


class RewardTotalTest(unittest.TestCase):
    def test_the_total_is_the_weighted_sum_times_the_period(self):
        reward = Reward(WEIGHTS, True, 0.02, np.zeros(12))
        total = reward.total(terms([1.0, 1.0, 0.0], [0, 1, 2]))
        np.testing.assert_allclose(total, [0.02 * 1.5, 0.02 * (1.5 - 10.0), 0.02 * -20.0])

    def test_only_positive_clips_each_step_at_zero(self):
        reward = Reward(WEIGHTS, True, 0.02, np.zeros(12), only_positive=True)
        total = reward.total(terms([1.0, 1.0, 0.0, 0.5], [0, 1, 2, 0]))
        np.testing.assert_allclose(total, [0.02 * 1.5, 0.0, 0.0, 0.02 * 0.75])


class OverspeedTest(unittest.TestCase):
    def test_only_speed_past_the_command_costs(self):
        """The base frame's forward speed over the command, squared; slower, sideways or backwards is free."""
        n = 5
        env = types.SimpleNamespace(
            rewards=np.zeros((n, 7), np.float32), imu_gyroscope=np.zeros((n, 3), np.float32),
            imu_quaternion=np.tile(np.float32([1, 0, 0, 0]), (n, 1)), q=np.zeros((n, 12), np.float32),
            target_speed=np.float32([0.5, 0.5, 0.5, 0.5, 0.8]),
            base_lin_vel=np.float32([[0.3, 0, 0], [0.5, 0, 0], [1.0, 0.9, 0], [-1.0, 0, 0], [1.1, 0, 0]]))
        reward = Reward({"overspeed": -1.0}, True, 0.02, np.zeros(12))
        raw = reward.terms(env, np.zeros((n, 12)), np.zeros((n, 12)))[:, TERMS.index("overspeed")]
        np.testing.assert_allclose(raw, [0.0, 0.0, 0.25, 0.0, 0.09], atol=1e-6)
        np.testing.assert_allclose(reward.total(reward.terms(env, np.zeros((n, 12)), np.zeros((n, 12)))),
                                   -0.02 * raw, atol=1e-9)


if __name__ == "__main__":
    unittest.main()
