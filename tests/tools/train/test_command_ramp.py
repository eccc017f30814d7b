#!/usr/bin/python3
"""The speed command's ramp (env.command_accel): every episode's command rises from 0 by
command_accel x the control period a step, as burrow-controller's command shaper ramps it at
Walk's start, up to the episode's target speed; 0 gives the target from the first step. The
observation and the env's command carry the ramped value. teacher.py eval ramps as the controller.

Usage: test_command_ramp.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import unittest

import numpy as np

import support
from train import config, evaluate


def ramp_env(accel, stand_share=0.0):
    cfg = copy.deepcopy(support.tiny_config())
    cfg["env"]["command_accel"] = accel
    cfg["env"]["stand_share"] = stand_share
    cfg["env"]["episode_length_s"] = 2.0
    env = support.teacher_env(cfg, 5)
    env.reset_all()
    return env


class CommandRampTest(unittest.TestCase):
    def test_the_command_rises_at_the_rate_up_to_the_target(self):
        env = ramp_env(1.0, stand_share=0.3)
        period = env.env.control_period
        standing = env.target_speed == 0
        self.assertTrue(standing.any() and not standing.all(), env.target_speed)
        hold = np.zeros((env.num_worlds, 12), np.float32)
        for step in range(45):  # 0.9 s: every target (0.4-0.8 m/s) reached on the way
            expected = np.minimum(env.target_speed, np.float32(1.0 * period * (step + 1)))
            np.testing.assert_allclose(np.asarray(env.env.target_speed), expected, rtol=1e-6)
            np.testing.assert_allclose(np.asarray(env.env.command)[:, 0], expected, rtol=1e-6)
            self.assertTrue(np.all(np.asarray(env.env.command)[standing, 0] == 0))
            _, _, _, ended, _, _ = env.step(hold, auto_reset=False)
            self.assertFalse(ended.any())
        np.testing.assert_array_equal(np.asarray(env.env.target_speed), env.target_speed)

    def test_a_new_episode_starts_its_ramp_again(self):
        env = ramp_env(1.0)
        hold = np.zeros((env.num_worlds, 12), np.float32)
        for _ in range(30):
            env.step(hold)
        env._new_episodes(np.array([2]))
        speed = np.asarray(env.env.target_speed)
        self.assertAlmostEqual(float(speed[2]), env.env.control_period, places=6)
        others = np.arange(env.num_worlds) != 2  # 30 steps into theirs (or a fall's new one)
        expected = np.minimum(env.target_speed, np.float32(env.env.control_period * (env.age + 1)))
        np.testing.assert_allclose(speed[others], expected[others], rtol=1e-6)
        self.assertGreater(int((env.age[others] == 30).sum()), 0)

    def test_zero_commands_the_target_from_the_first_step(self):
        env = ramp_env(0.0)
        np.testing.assert_array_equal(np.asarray(env.env.target_speed), env.target_speed)
        env.step(np.zeros((env.num_worlds, 12), np.float32))
        np.testing.assert_array_equal(np.asarray(env.env.target_speed), env.target_speed)

    def test_a_negative_rate_is_named_and_the_eval_ramps(self):
        with self.assertRaisesRegex(config.ConfigError, r"env\.command_accel: expected >= 0 m/s\^2, got -1"):
            ramp_env(-1.0)
        cfg = support.tiny_config()
        self.assertEqual(cfg["env"]["command_accel"], 0.0)
        self.assertEqual(evaluate.eval_config(cfg, [(0.4, 0)], 2)["env"]["command_accel"], 1.0)


if __name__ == "__main__":
    unittest.main()
