#!/usr/bin/python3
"""Settled episodes (env.settle): that share of the episodes starts as burrow-controller's Walk does,
from the robot description's stand pose held under the posture gains for a drawn time, on its feet
and at rest; the others from the spawn. teacher.py eval settles every trial for eval.settle_s.

Usage: test_settle_episodes.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import unittest

import numpy as np

import support
from train import config, evaluate

STAND = np.array([0.0, 0.67, -1.3] * 4)  # config/robots/go2/robot.yaml poses.stand, SDK order


def settle_env(share, seconds=(1.0, 2.0), worlds=8, cfg=None):
    cfg = copy.deepcopy(cfg or support.tiny_config())
    cfg["env"]["num_worlds"] = worlds
    cfg["env"]["settle"]["share"] = share
    cfg["env"]["settle"]["seconds"] = list(seconds)
    env = support.teacher_env(cfg, 7)
    env.reset_all()
    return env


class SettleEpisodesTest(unittest.TestCase):
    def test_settled_worlds_start_standing_the_others_from_the_spawn(self):
        env = settle_env(0.5)
        settled = env.settle_s > 0
        self.assertTrue(settled.any() and not settled.all(), env.settle_s)
        self.assertTrue(np.all((env.settle_s[settled] >= 1.0) & (env.settle_s[settled] <= 2.0)), env.settle_s)
        np.testing.assert_array_equal(np.asarray(env.env.episode_step), 0)
        feet = np.asarray(env.env.foot_force)
        q = np.asarray(env.env.q, np.float64)
        dq = np.asarray(env.env.dq, np.float64)
        # Settled: on all four feet, near the stand pose, at rest.
        self.assertTrue(np.all(feet[settled] > 0), feet[settled])
        self.assertLess(np.abs(q[settled] - STAND).max(), 0.15)  # sagging under up to 3 kg added
        self.assertLess(np.abs(dq[settled]).max(), 0.2)
        # From the spawn: the stand pose exactly (float32), still in the air above the platform.
        np.testing.assert_array_equal(q[~settled], np.tile(STAND.astype(np.float32), (int((~settled).sum()), 1)))
        np.testing.assert_array_equal(feet[~settled], 0)
        # The policy's first observation carries the settled joint positions.
        obs = env.build_observation()
        self.assertFalse(np.array_equal(obs[settled][0], obs[~settled][0]))

    def test_none_without_the_share_and_the_draws_are_unchanged(self):
        with_field = settle_env(0.0)
        self.assertTrue(np.all(with_field.settle_s == 0))
        cfg = copy.deepcopy(support.tiny_config())
        del cfg["env"]["settle"]  # a config from before env.settle: the same episodes
        cfg = config.complete(cfg, "test")
        self.assertEqual(settle_env(0.0, cfg=cfg).reset_seed.tobytes(), with_field.reset_seed.tobytes())
        self.assertEqual(settle_env(0.0, cfg=cfg).target_speed.tobytes(), with_field.target_speed.tobytes())

    def test_a_bad_share_or_time_is_named(self):
        with self.assertRaisesRegex(config.ConfigError, r"env\.settle\.share: expected a share in \[0, 1\], got 2"):
            settle_env(2.0)
        with self.assertRaisesRegex(config.ConfigError, r"env\.settle\.seconds: expected \[lo, hi\]"):
            settle_env(0.5, seconds=(2.0, 1.0))
        cfg = copy.deepcopy(support.tiny_config())
        cfg["eval"]["settle_s"] = -1.0
        with self.assertRaisesRegex(config.ConfigError, r"eval\.settle_s: expected 0-10 s, got -1"):
            evaluate.eval_config(cfg, [(0.4, 0)], 2)

    def test_the_eval_settles_every_trial_for_its_time(self):
        cfg = support.tiny_config()
        self.assertEqual(cfg["eval"]["settle_s"], 1.5)
        ecfg = evaluate.eval_config(cfg, [(0.4, 0)], 3)
        self.assertEqual((ecfg["env"]["settle"]["share"], ecfg["env"]["settle"]["seconds"]), (1.0, [1.5, 1.5]))
        cfg = copy.deepcopy(cfg)
        cfg["eval"]["settle_s"] = 0.0
        self.assertEqual(evaluate.eval_config(cfg, [(0.4, 0)], 3)["env"]["settle"]["share"], 0.0)


if __name__ == "__main__":
    unittest.main()
