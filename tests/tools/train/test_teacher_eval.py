#!/usr/bin/python3
"""teacher.py eval's trials: with eval.spawn_yaw and eval.spawn_jitter they start at different yaws
and places (a row is not N copies of one episode, which made every row all-or-nothing; the jitter
is burrow-eval's, so the entrance step meets each trial's gait at another phase), with 0 identically;
every trial walks at eval.target_speed, whatever share of standing episodes training had.

Usage: test_teacher_eval.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import unittest

import numpy as np

import support
from train import bundle as bundle_module
from train import evaluate
from train.env import TeacherEnv, import_batch_env


def eval_env(cfg, trials):
    """The eval's env of the tiny config's first row, right after its reset."""
    rows = [(float(cfg["eval"]["radii"][0]), int(cfg["eval"]["obstacles"][0]))]
    ecfg = evaluate.eval_config(cfg, rows, trials)
    env = TeacherEnv(ecfg, bundle_module.load_bundle(cfg["warm_start"]), bundle_module.observation_spec(cfg),
                     np.random.default_rng(0), import_batch_env(support.MODULE_DIR),
                     episode_length_s=cfg["eval"]["episode_length_s"], curriculum=False)
    env.reset_all(radius=np.full(trials, rows[0][0]), obstacles=np.full(trials, rows[0][1]))
    return env


def start_state(cfg, trials):
    """(base yaw, progress along the pipe) of every trial right after the eval's reset."""
    env = eval_env(cfg, trials)
    return np.array(env.env.imu_rpy)[:, 2].copy(), np.array(env.env.progress, np.float64)


class EvalSpawnTest(unittest.TestCase):
    def test_the_default_jitters_the_spawn_yaw_and_place_within_their_bounds(self):
        cfg = support.tiny_config()
        self.assertEqual(cfg["eval"]["spawn_yaw"], 0.02)
        self.assertEqual(cfg["eval"]["spawn_jitter"], [0.1, 0.02])
        yaws, progress = start_state(cfg, 4)
        self.assertEqual(len(np.unique(yaws)), 4)
        self.assertLessEqual(np.abs(yaws).max(), 0.02 + 1e-3)  # + the IMU's settling at reset
        self.assertEqual(len(np.unique(progress)), 4)
        self.assertLessEqual(progress.max() - progress.min(), 2 * 0.1 + 1e-3)

    def test_zero_gives_identical_trials(self):
        cfg = copy.deepcopy(support.tiny_config())
        cfg["eval"]["spawn_yaw"] = 0.0
        cfg["eval"]["spawn_jitter"] = [0.0, 0.0]
        self.assertEqual(evaluate.eval_config(cfg, [(0.4, 0)], 2)["env"]["randomisation"], {})
        yaws, progress = start_state(cfg, 3)
        self.assertTrue(np.all(yaws == yaws[0]))
        self.assertTrue(np.all(progress == progress[0]))

    def test_every_trial_walks_even_when_training_had_standing_episodes(self):
        # env.stand_share is training's: an eval trial commanded 0 m/s can only fail.
        cfg = copy.deepcopy(support.tiny_config())
        cfg["env"]["stand_share"] = 0.5
        env = eval_env(cfg, 16)
        np.testing.assert_array_equal(env.target_speed, np.float32(cfg["eval"]["target_speed"]))

    def test_a_jitter_that_is_not_two_distances_names_the_key(self):
        cfg = copy.deepcopy(support.tiny_config())
        cfg["eval"]["spawn_jitter"] = [0.1]
        with self.assertRaisesRegex(Exception, r"eval\.spawn_jitter: expected \[x, y\]"):
            evaluate.eval_config(cfg, [(0.4, 0)], 2)


if __name__ == "__main__":
    unittest.main()
