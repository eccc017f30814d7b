#!/usr/bin/python3
"""Training's actions become the targets the robot gets: PolicyRuntime's arithmetic, then
burrow-controller's clamp to the URDF joint limits minus the deploy configs' margin.

Usage: test_action_mapping.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import os
import unittest
import xml.etree.ElementTree as ElementTree

import numpy as np
import yaml

import support
from train import bundle
from train.env import TeacherEnv, import_batch_env
from train.policy_io import SDK_JOINTS, ActionMapping

URDF = os.path.join(support.REPO, "config", "robots", "go2", "go2.urdf")
DEPLOY_CONFIGS = [os.path.join(support.REPO, "config", "deploy", name) for name in ("sim.yaml", "go2.yaml")]


def urdf_limits():
    """[12, 2] (lower, upper) of the URDF's joints in SDK order, read straight from the XML."""
    joints = {j.get("name"): j.find("limit") for j in ElementTree.parse(URDF).getroot().iter("joint")}
    return np.array([[float(joints[name].get("lower")), float(joints[name].get("upper"))] for name in SDK_JOINTS])


class ActionMappingClamp(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cfg = copy.deepcopy(support.tiny_config())
        cfg["env"]["num_worlds"] = 2
        cls.margin = cfg["env"]["joint_limit_margin_rad"]
        cls.walker = bundle.load_bundle(support.WALKER)
        cls.env = TeacherEnv(cfg, cls.walker, cls.walker["observations"][0], np.random.default_rng(0),
                             import_batch_env(support.MODULE_DIR), curriculum=False)

    def test_the_env_reports_the_urdf_limits(self):
        np.testing.assert_array_equal(self.env.env.joint_position_limits, urdf_limits())

    def test_the_margin_is_the_deploy_configs(self):
        for path in DEPLOY_CONFIGS:
            with open(path) as f:
                self.assertEqual(yaml.safe_load(f)["safety"]["joint_limit_margin_rad"], self.margin, path)

    def test_targets_past_a_limit_are_clamped_inside_it_by_the_margin(self):
        mapping = self.env.action
        unclamped = ActionMapping(self.walker, 2)
        raw = np.zeros((2, 12), np.float32)
        raw[0, :] = 20.0   # every joint far past its upper limit (calf: -1.5 + 0.25 x 20)
        raw[1, :] = -20.0  # ... and its lower one
        q = mapping.targets(raw)
        limits = urdf_limits()
        np.testing.assert_array_equal(q[0], (limits[:, 1] - self.margin).astype(np.float32))
        np.testing.assert_array_equal(q[1], (limits[:, 0] + self.margin).astype(np.float32))
        self.assertTrue((unclamped.targets(raw)[0] > q[0]).all(), "the raw targets were not past the limits")
        # The policy's own memory of its action is the raw one, as on the robot (PolicyRuntime
        # keeps the clipped action; the controller clamps only the target).
        np.testing.assert_array_equal(mapping.last_action, np.clip(raw, mapping.clip_min, mapping.clip_max))

    def test_targets_inside_the_limits_are_untouched(self):
        raw = np.random.default_rng(1).uniform(-1.0, 1.0, (2, 12)).astype(np.float32)
        np.testing.assert_array_equal(self.env.action.targets(raw), ActionMapping(self.walker, 2).targets(raw))


if __name__ == "__main__":
    unittest.main()
