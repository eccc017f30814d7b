#!/usr/bin/python3
"""The warm start: at iteration 0 the teacher acts as the blind walker (config/policies/go2_robot_lab)
on the observations of a real rollout — its mean action equals the walker's policy.onnx run in
burrow's engine on the first 45 values, within 1e-5 — and the widened inputs (foot contacts,
privileged vector) have no effect yet. The observation and action plumbing is the walker's: run
through the teacher's environment on the flat floor, the walker walks.

Usage: test_teacher_warm_start.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import json
import os
import subprocess
import unittest

import numpy as np
import torch

import support
from train import bundle, trainer
from train.env import TeacherEnv, import_batch_env
from train.model import OnnxPolicy

WALKER_INPUTS = 45


class WarmStart(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cfg = support.tiny_config()
        _, _, cls.env, cls.model, _, _ = trainer.build(cls.cfg, support.MODULE_DIR)

    def rollout(self, steps):
        """Observations of the iteration-0 teacher driving the worlds (mean actions)."""
        obs = self.env.reset_all()
        seen = []
        for _ in range(steps):
            seen.append(obs.copy())
            with torch.no_grad():
                action = self.model.action_mean(torch.from_numpy(obs)).numpy()
            obs = self.env.step(action)[0]
        return np.concatenate(seen)

    def test_teacher_acts_as_the_blind_walker(self):
        observations = self.rollout(40)[::7]
        self.assertTrue((observations[:, 45:49] == 1.0).any(), "no foot contact seen: weak test")
        with torch.no_grad():
            teacher = self.model.action_mean(torch.from_numpy(observations)).numpy()
        work = support.fresh_dir("warm_start")
        os.makedirs(work)
        inputs = os.path.join(work, "in.json")
        outputs = os.path.join(work, "out.json")
        with open(inputs, "w") as f:
            json.dump({"cases": [{"inputs": {"obs": {"shape": [1, WALKER_INPUTS], "data": o[:WALKER_INPUTS].tolist()}}}
                                 for o in observations]}, f)
        subprocess.run([support.INFER, "run", "--model", os.path.join(support.WALKER, "policy.onnx"),
                        "--inputs", inputs, "--outputs", outputs], check=True, capture_output=True)
        with open(outputs) as f:
            walker = np.array([c["outputs"]["actions"]["data"] for c in json.load(f)["cases"]], np.float32)
        np.testing.assert_allclose(teacher, walker, rtol=1e-5, atol=1e-5)
        self.assertGreater(float(np.abs(walker).max()), 0.1)

    def test_new_inputs_have_no_effect_at_iteration_zero(self):
        observations = torch.from_numpy(self.rollout(10))
        changed = observations.clone()
        noise = torch.randn(changed[:, WALKER_INPUTS:].shape, generator=torch.Generator().manual_seed(1))
        changed[:, WALKER_INPUTS:] = noise
        with torch.no_grad():
            a = self.model.action_mean(observations)
            b = self.model.action_mean(changed)
        self.assertTrue(torch.equal(a, b))
        # ... while the encoder does produce a latent (its columns, not its output, are zero).
        with torch.no_grad():
            latent = self.model.encoder(observations[:, bundle.PROPRIO:])
        self.assertGreater(float(latent.abs().max()), 1e-3)
        self.assertEqual(float(self.model.log_std.exp().mean()), np.float32(self.cfg["model"]["init_std"]))

    def test_walker_walks_through_the_teachers_environment_on_flat_ground(self):
        cfg = copy.deepcopy(self.cfg)
        cfg["env"]["scenario"] = "config/scenarios/flat.yaml"
        cfg["env"]["scenario_overrides"] = {"physics": {"timestep": 0.005}, "camera": {"enabled": False}}
        cfg["env"]["randomisation"] = {}
        cfg["env"]["num_worlds"] = 2
        cfg["env"]["target_speed"] = [0.5, 0.5]
        walker_bundle = bundle.load_bundle(support.WALKER)
        env = TeacherEnv(cfg, walker_bundle, walker_bundle["observations"][0], np.random.default_rng(0),
                         import_batch_env(support.MODULE_DIR), episode_length_s=6.0, curriculum=False)
        walker = OnnxPolicy(os.path.join(support.WALKER, "policy.onnx"))
        obs = env.reset_all()
        for _ in range(250):  # 5 s
            with torch.no_grad():
                obs, _, _, ended, _, _ = env.step(walker(torch.from_numpy(obs)).numpy(), auto_reset=False)
            self.assertFalse(ended.any(), "the walker fell on the flat floor")
        walked = env.env.progress - env.start_progress
        # docs: ~0.46 m/s for 0.5 asked; a wrong sign or joint order falls or stands still.
        self.assertTrue(((walked > 1.5) & (walked < 3.0)).all(), walked)

    def test_walker_walks_into_the_first_curriculum_levels_pipe(self):
        # Level 0: the widest pipe, a flush entrance, grippy walls. Before the staves overlapped,
        # a foot stuck between two of them and the walker fell within 0.5 m, every time.
        cfg = copy.deepcopy(self.cfg)
        cfg["env"]["num_worlds"] = 3
        cfg["env"]["target_speed"] = [0.5, 0.5]
        cfg["env"]["randomisation"] = {"wall_friction": [0.2, 0.8]}
        cfg["env"]["scenario_overrides"]["pushes"] = {"interval_s": 0.0}
        cfg["curriculum"]["initial_max_level"] = 0
        walker_bundle = bundle.load_bundle(support.WALKER)
        env = TeacherEnv(cfg, walker_bundle, walker_bundle["observations"][0], np.random.default_rng(0),
                         import_batch_env(support.MODULE_DIR), episode_length_s=8.0)
        curriculum = env.curriculum
        walker = OnnxPolicy(os.path.join(support.WALKER, "policy.onnx"))
        obs = env.reset_all()
        # The level's pipe, entrance and wall friction (within its band), not the scenario's draws.
        self.assertTrue((env.env.pipe_radius == np.float32(curriculum.radius[0])).all())
        self.assertTrue((env.entrance_height == 0.0).all())
        np.testing.assert_allclose(env.env.friction[:, 1], curriculum.wall_friction[0],
                                   atol=curriculum.wall_friction_band + 1e-6)
        for _ in range(350):  # 7 s: across the platform and some 2 m into the pipe
            with torch.no_grad():
                obs, _, _, ended, _, _ = env.step(walker(torch.from_numpy(obs)).numpy(), auto_reset=False)
            self.assertFalse(ended.any(), f"the walker fell at {env.env.progress[ended]} m")
        self.assertTrue((env.env.progress > 1.0).all(), env.env.progress)


if __name__ == "__main__":
    unittest.main()
