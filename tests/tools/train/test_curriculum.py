#!/usr/bin/python3
"""The curriculum's per-level quantities: the [first, last], [first, last, until_level] and
[first, last, from_level, until_level] forms, bad forms named, and the level moves.

Usage: test_curriculum.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import glob
import os
import unittest

import numpy as np

import support
from train import config
from train.curriculum import Curriculum


def curriculum(**overrides):
    cfg = copy.deepcopy(support.tiny_config()["curriculum"])
    cfg.update(levels=10, **overrides)
    return Curriculum(cfg, 8, np.random.default_rng(0))


class PerLevelTest(unittest.TestCase):
    def test_two_values_span_all_levels(self):
        c = curriculum(radius=[0.5, 0.2], obstacles=[0, 4])
        np.testing.assert_allclose(c.radius, [0.5, 0.47, 0.43, 0.4, 0.37, 0.33, 0.3, 0.27, 0.23, 0.2])
        self.assertEqual(c.obstacles.tolist(), [0, 0, 1, 1, 2, 2, 3, 3, 4, 4])

    def test_until_level_holds_the_last_value(self):
        c = curriculum(entrance_height=[0.0, 0.1, 3], wall_friction=[0.8, 0.2, 4])
        np.testing.assert_allclose(c.entrance_height, [0.0, 0.03, 0.07] + [0.1] * 7)
        np.testing.assert_allclose(c.wall_friction, [0.8, 0.65, 0.5, 0.35] + [0.2] * 6)

    def test_from_level_holds_the_first_value(self):
        c = curriculum(radius=[0.5, 0.2, 3, 9], obstacles=[0, 4, 5, 9])
        np.testing.assert_allclose(c.radius, [0.5] * 4 + [0.45, 0.4, 0.35, 0.3, 0.25, 0.2])
        self.assertEqual(c.obstacles.tolist(), [0] * 6 + [1, 2, 3, 4])

    def test_empty_means_not_per_level(self):
        c = curriculum(entrance_height=[], wall_friction=[])
        self.assertIsNone(c.entrance_height)
        self.assertIsNone(c.wall_friction_for(np.arange(3), np.random.default_rng(0)))

    def test_bad_forms_are_named(self):
        with self.assertRaisesRegex(ValueError, r"curriculum\.wall_friction must be"):
            curriculum(wall_friction=[0.8])
        with self.assertRaisesRegex(ValueError, r"curriculum\.radius: from_level 5"):
            curriculum(radius=[0.5, 0.2, 5, 3])


class ShippedConfigsTest(unittest.TestCase):
    def test_every_teacher_config_loads_and_its_curriculum_builds(self):
        # The students' configs have student.py's schema.
        paths = sorted(glob.glob(os.path.join(support.REPO, "tools", "train", "configs", "teacher*.yaml")))
        self.assertGreaterEqual(len(paths), 3)  # teacher, _step_first, _tiny
        for path in paths:
            with self.subTest(config=os.path.basename(path)):
                cfg = config.load(path)
                c = Curriculum(cfg["curriculum"], 4, np.random.default_rng(0))
                self.assertEqual(len(c.radius), cfg["curriculum"]["levels"])
                self.assertTrue(np.all(np.diff(c.radius) <= 0))  # never wider at a higher level

    def test_step_first_holds_the_radius_while_the_step_grows(self):
        cfg = config.load(os.path.join(support.REPO, "tools", "train", "configs", "teacher_step_first.yaml"))
        c = Curriculum(cfg["curriculum"], 4, np.random.default_rng(0))
        np.testing.assert_allclose(c.radius[:4], 0.5)
        np.testing.assert_allclose(c.entrance_height[:4], [0.0, 0.03, 0.07, 0.1])
        np.testing.assert_allclose(c.wall_friction[3:], 0.2)
        self.assertEqual(c.obstacles[:4].tolist(), [0, 0, 0, 0])


class MovesTest(unittest.TestCase):
    def test_up_down_and_wrap(self):
        c = curriculum()
        c.level[:] = [0, 4, 4, 9, 0, 0, 0, 0]
        worlds = np.arange(4)
        expected = 0.5 * 20.0
        walked = np.array([0.9, 0.5, 0.3, 0.9]) * expected
        up = c.update(worlds, walked, np.full(4, 0.5), 20.0, np.zeros(4, bool), np.random.default_rng(1))
        self.assertEqual(up.tolist(), [True, False, False, True])
        self.assertEqual(c.level[:3].tolist(), [1, 4, 3])
        self.assertTrue(0 <= c.level[3] < 10)  # past the top: a random level


if __name__ == "__main__":
    unittest.main()
