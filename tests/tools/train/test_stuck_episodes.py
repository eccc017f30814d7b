#!/usr/bin/python3
"""Stuck episodes (env.stuck): a walking episode that made no `distance` m of progress along the pipe
for `seconds` ends there, terminal (no future value, as a fall), as burrow-eval's stuck rule ends a
trial; progress restarts the clock, standing episodes are never stuck, 0 s turns it off, and a
resume replays the clock with the episodes.

Usage: test_stuck_episodes.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import unittest

import numpy as np

import support
from train import config
from train.env import DONE_STUCK, TeacherEnv
from train.trainer import _episode_stats


def stuck_env(seconds, stand_share=0.5, distance=0.1):
    cfg = copy.deepcopy(support.tiny_config())
    cfg["env"]["stand_share"] = stand_share
    cfg["env"]["stuck"] = {"seconds": seconds, "distance": distance}
    env = support.teacher_env(cfg, 6)
    env.reset_all()
    return env


def first_ends(env, steps):
    """(world -> (step, reason, terminal) of its first episode end, the ended episodes' statistics)
    within `steps` steps of the held pose."""
    hold = np.zeros((env.num_worlds, 12), np.float32)  # raw action 0: the default pose, walks nowhere
    ends, seen = {}, []
    for step in range(1, steps + 1):
        _, _, terminal, ended, _, episodes = env.step(hold)
        if episodes is not None:
            seen.append(episodes)
        for k, world in enumerate(np.flatnonzero(ended)):
            ends.setdefault(int(world), (step, int(episodes["reason"][k]), bool(terminal[world])))
    return ends, seen


class StuckEpisodesTest(unittest.TestCase):
    def test_a_walking_episode_that_goes_nowhere_ends_stuck_and_terminal(self):
        env = stuck_env(0.3)
        walking = np.flatnonzero(env.target_speed > 0)
        standing = np.flatnonzero(env.target_speed == 0)
        self.assertTrue(len(walking) and len(standing), env.target_speed)
        steps = int(round(0.3 / env.env.control_period))
        ends, seen = first_ends(env, steps + 2)
        for world in walking:
            self.assertEqual(ends.get(int(world)), (steps, DONE_STUCK, True), f"walking world {world}")
        for world in standing:
            self.assertNotIn(int(world), ends, f"standing world {world} was ended")
        stats = _episode_stats(seen)  # the log's counts
        self.assertEqual((stats["stuck"], stats["episodes"], stats["fell"]), (len(walking), len(walking), 0))

    def test_off_at_zero_seconds(self):
        env = stuck_env(0.0)
        self.assertEqual(first_ends(env, env.max_steps - 2)[0], {})

    def test_progress_restarts_the_clock(self):
        # The rule alone, on recorded progress: a unit test of TeacherEnv._stuck without physics.
        env = object.__new__(TeacherEnv)
        env.num_worlds, env.stuck_steps, env.stuck_distance = 2, 3, 0.1
        env.target_speed = np.array([0.5, 0.5], np.float32)
        env.stuck_progress = np.zeros(2)
        env.stuck_age = np.zeros(2, np.int64)
        env.age = np.zeros(2, np.int64)

        class Progress:
            progress = np.zeros(2, np.float32)
        env.env = Progress()
        stuck = []
        for step, (a, b) in enumerate([(0.05, 0.0), (0.12, 0.0), (0.15, 0.05), (0.2, 0.09), (0.3, 0.11)], 1):
            env.age[:] = step
            env.env.progress = np.array([a, b], np.float32)
            stuck.append(env._stuck().tolist())
        # World 0 made 0.1 m at step 2 and again at step 5; world 1 none before its 3rd step.
        self.assertEqual(stuck, [[False, False], [False, False], [False, True], [False, True], [False, False]])

    def test_bad_values_are_named(self):
        with self.assertRaisesRegex(config.ConfigError, r"env\.stuck: expected seconds >= 0 and distance > 0 m"):
            stuck_env(1.0, distance=0.0)

    def test_a_resume_replays_the_clock(self):
        env = stuck_env(0.3, stand_share=0.0)
        hold = np.zeros((env.num_worlds, 12), np.float32)
        for _ in range(5):
            env.step(hold)
        state = env.state_dict()
        again = stuck_env(0.3, stand_share=0.0)
        again.load_state_dict(state)
        np.testing.assert_array_equal(again.stuck_age, env.stuck_age)
        np.testing.assert_array_equal(again.stuck_progress, env.stuck_progress)
        self.assertEqual(first_ends(again, 20)[0], first_ends(env, 20)[0])


if __name__ == "__main__":
    unittest.main()
