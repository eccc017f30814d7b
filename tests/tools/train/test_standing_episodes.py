#!/usr/bin/python3
"""Standing episodes (env.stand_share): that share of the episodes is commanded 0 m/s; their
linear_velocity term is exp(-|v_xy|^2 / 0.25) instead of the env's ill-conditioned one, they succeed
by lasting, they leave their world's curriculum level alone, and the log counts them apart.

Usage: test_standing_episodes.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import unittest

import numpy as np

import support
from train import config
from train.env import DONE_TIMEOUT
from train.rewards import STANDING_SIGMA, TERMS
from train.trainer import _episode_stats


def standing_env(share, level=2):
    cfg = copy.deepcopy(support.tiny_config())
    cfg["env"]["num_worlds"] = 8
    cfg["env"]["stand_share"] = share
    env = support.teacher_env(cfg, 4)
    env.curriculum.level[:] = level
    env.reset_all()
    return env


class StandingEpisodesTest(unittest.TestCase):
    def test_a_share_of_the_episodes_is_commanded_zero(self):
        env = standing_env(0.5)
        standing = env.target_speed == 0
        self.assertTrue(standing.any() and not standing.all(), env.target_speed)
        np.testing.assert_array_equal(np.asarray(env.env.command)[standing, 0], 0.0)
        lo, hi = env.speed_range
        self.assertTrue(np.all((env.target_speed[~standing] >= lo) & (env.target_speed[~standing] <= hi)))

    def test_none_without_the_share(self):
        self.assertTrue(np.all(standing_env(0.0).target_speed > 0))

    def test_a_share_outside_zero_to_one_is_named(self):
        with self.assertRaisesRegex(config.ConfigError, r"env\.stand_share: expected a share in \[0, 1\], got 1\.5"):
            standing_env(1.5)

    def test_reward_success_levels_and_log(self):
        env = standing_env(0.5)
        n = env.num_worlds
        standing = env.target_speed == 0
        hold = np.zeros((n, 12), np.float32)  # raw action 0: the default pose
        velocity = TERMS.index("linear_velocity")
        first_end = {}  # world -> (success, reason, level after, standing) of its first episode
        episodes_seen = []
        for step in range(env.max_steps + 1):
            _, _, _, ended, _, episodes = env.step(hold)
            if step == 0:
                v = np.asarray(env.env.base_lin_vel, np.float64)[standing, :2]
                expected = np.exp(-np.sum(v ** 2, axis=1) / STANDING_SIGMA)
                np.testing.assert_allclose(env.last_terms[standing, velocity], expected, rtol=1e-12)
                self.assertTrue(np.all((expected > 0) & (expected <= 1)))
                # The walking worlds keep the env's own term.
                np.testing.assert_array_equal(env.last_terms[~standing, velocity],
                                              np.asarray(env.env.rewards, np.float64)[~standing, velocity])
            if episodes is None:
                continue
            episodes_seen.append(episodes)
            for k, world in enumerate(np.flatnonzero(ended)):
                first_end.setdefault(world, (bool(episodes["success"][k]), int(episodes["reason"][k]),
                                             int(env.curriculum.level[world]), bool(episodes["standing"][k])))
        self.assertEqual(sorted(first_end), list(range(n)))  # every world ended its 1 s episode
        for world, (success, reason, level, stood) in first_end.items():
            self.assertEqual(stood, bool(standing[world]))
            if stood:
                self.assertEqual(level, 2, f"world {world}: a standing episode moved its level")
                self.assertEqual(success, reason == DONE_TIMEOUT)
            else:  # holding the pose walks nowhere: down a level
                self.assertEqual(level, 1, f"world {world}")
                self.assertFalse(success)
        stats = _episode_stats(episodes_seen)
        stood = sum(int(ep["standing"].sum()) for ep in episodes_seen)
        self.assertEqual(stats["standing_episodes"][0], stood)
        self.assertEqual(stats["episodes"] + stood, sum(len(ep["reason"]) for ep in episodes_seen))
        self.assertEqual(sum(entry[0] for entry in stats["episodes_by_radius"].values()), stats["episodes"])


if __name__ == "__main__":
    unittest.main()
