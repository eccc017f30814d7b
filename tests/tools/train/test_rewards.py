#!/usr/bin/python3
"""The reward's total: weights x terms x control period, and with rewards.only_positive clipped at 0
per step (legged_gym's only_positive_rewards), so a fall that ends the costs never pays.

Usage: test_rewards.py MODULE_DIR BURROW_INFER WORK_DIR
"""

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


if __name__ == "__main__":
    unittest.main()
