#!/usr/bin/python3
"""Settled episodes (env.settle): that share of the episodes starts as burrow-controller's Walk does,
from the robot description's stand pose held under the posture gains for a drawn time, on its feet
and at rest; the others from the spawn. With env.settle.stand_up the robot gets there as burrow-eval's
trials do through burrow-controller (limp, fold, rise: another stance), with the deploy config's
timing. teacher.py eval settles every trial for eval.settle_s, stood up.

Usage: test_settle_episodes.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import os
import unittest

import numpy as np
import yaml

import support
from train import config, evaluate

STAND = np.array([0.0, 0.67, -1.3] * 4)  # config/robots/go2/robot.yaml poses.stand, SDK order


def settle_env(share, seconds=(1.0, 2.0), worlds=8, cfg=None, stand_up=False):
    cfg = copy.deepcopy(cfg or support.tiny_config())
    cfg["env"]["num_worlds"] = worlds
    cfg["env"]["settle"]["share"] = share
    cfg["env"]["settle"]["seconds"] = list(seconds)
    cfg["env"]["settle"]["stand_up"]["enabled"] = stand_up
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

    def test_standing_up_first_ends_in_another_stance_at_rest(self):
        held = settle_env(1.0, seconds=(1.3, 1.3), worlds=4)
        stood = settle_env(1.0, seconds=(1.3, 1.3), worlds=4, stand_up=True)
        np.testing.assert_array_equal(stood.reset_seed, held.reset_seed)  # the same episodes
        q_held, q_stood = np.asarray(held.env.q, np.float64), np.asarray(stood.env.q, np.float64)
        self.assertTrue(np.all(np.asarray(stood.env.foot_force) > 0))
        self.assertLess(np.abs(q_stood - STAND).max(), 0.15)
        self.assertLess(np.abs(np.asarray(stood.env.dq)).max(), 0.2)
        self.assertGreater(np.abs(q_stood - q_held).max(), 0.01)  # the fold leaves the feet elsewhere
        np.testing.assert_array_equal(np.asarray(stood.env.episode_step), 0)

    def test_the_stand_up_timing_is_the_deploy_configs(self):
        with open(os.path.join(support.REPO, "config", "deploy", "sim.yaml")) as f:
            deploy = yaml.safe_load(f)
        up = config.DEFAULTS["env"]["settle"]["stand_up"]
        for key in ("tuck_s", "stand_up_s", "stand_s"):
            self.assertEqual(up[key], deploy["posture"][key], key)
        self.assertEqual(up["max_target_step_rad"], deploy["safety"]["max_target_step_rad"])
        self.assertEqual(config.DEFAULTS["env"]["joint_limit_margin_rad"], deploy["safety"]["joint_limit_margin_rad"])
        self.assertEqual(config.DEFAULTS["env"]["settle"]["kp"], deploy["posture"]["kp"])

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
        self.assertTrue(ecfg["env"]["settle"]["stand_up"]["enabled"])  # burrow-eval's start, whatever training did
        cfg = copy.deepcopy(cfg)
        cfg["eval"]["stand_up"] = False
        self.assertFalse(evaluate.eval_config(cfg, [(0.4, 0)], 3)["env"]["settle"]["stand_up"]["enabled"])
        cfg = copy.deepcopy(cfg)
        cfg["eval"]["settle_s"] = 0.0
        self.assertEqual(evaluate.eval_config(cfg, [(0.4, 0)], 3)["env"]["settle"]["share"], 0.0)


if __name__ == "__main__":
    unittest.main()
