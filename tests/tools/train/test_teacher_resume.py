#!/usr/bin/python3
"""Checkpoints resume bit for bit: N iterations straight equal N/2, stop, resume, N/2 (networks,
optimiser, random states, environment episodes and the log, timing fields aside); and the
environment's replay restores worlds whose episodes started at different steps, settled or not and
with ramped commands, exactly.

Usage: test_teacher_resume.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import os
import unittest

import numpy as np
import torch

import support
from train import checkpoint, training_log


def without_timing(records):
    return [{k: v for k, v in r.items() if k not in training_log.TIMING_FIELDS} for r in records]


def assert_same_state(test, a, b, path=""):
    """Recursively equal, tensors and arrays bit for bit."""
    if isinstance(a, torch.Tensor):
        test.assertTrue(isinstance(b, torch.Tensor) and a.dtype == b.dtype and torch.equal(a, b), path)
    elif isinstance(a, np.ndarray):
        test.assertTrue(isinstance(b, np.ndarray) and a.dtype == b.dtype and a.tobytes() == b.tobytes(), path)
    elif isinstance(a, dict):
        test.assertEqual(sorted(a, key=str), sorted(b, key=str), path)
        for key in a:
            assert_same_state(test, a[key], b[key], f"{path}.{key}")
    elif isinstance(a, (list, tuple)):
        test.assertEqual(len(a), len(b), path)
        for k, (x, y) in enumerate(zip(a, b)):
            assert_same_state(test, x, y, f"{path}[{k}]")
    else:
        test.assertEqual(a, b, path)


class Resume(unittest.TestCase):
    def test_straight_equals_stop_and_resume(self):
        straight = support.fresh_dir("straight")
        resumed = support.fresh_dir("resumed")
        support.teacher("train", "--config", support.TINY, "--out", straight, "--quiet")
        # Stop after iteration 4: the tiny episodes (50 steps) ended at step 50 of 64, so the replay
        # restores episodes already under way, and the critic-only iteration lies before the stop.
        support.teacher("train", "--config", support.TINY, "--out", resumed, "--quiet", "--stop-at", "4")
        self.assertEqual(len(training_log.read(resumed)), 4)
        support.teacher("train", "--out", resumed, "--resume", "--quiet")
        a = checkpoint.load(checkpoint.latest(straight))
        b = checkpoint.load(checkpoint.latest(resumed))
        self.assertEqual(a["iteration"], support.tiny_config()["train"]["iterations"])
        for key in ("iteration", "env_steps", "model", "ppo", "numpy_rng", "torch_generator", "torch_rng", "env"):
            assert_same_state(self, a[key], b[key], key)
        self.assertEqual(without_timing(training_log.read(straight)), without_timing(training_log.read(resumed)))
        # The run did learn something, so equality is not that of two untouched networks.
        start = checkpoint.load(os.path.join(checkpoint.directory(resumed), "iter_000004.pt"))
        self.assertFalse(torch.equal(start["model"]["actor.0.weight"], a["model"]["actor.0.weight"]))

    def test_resume_refuses_another_config(self):
        run = support.fresh_dir("refuse")
        support.teacher("train", "--config", support.TINY, "--out", run, "--quiet", "--stop-at", "1")
        other = os.path.join(support.WORK, "other.yaml")
        with open(support.TINY) as f, open(other, "w") as g:
            g.write(f.read().replace("seed: 3", "seed: 4"))
        with self.assertRaises(AssertionError):
            support.teacher("train", "--config", other, "--out", run, "--resume", "--quiet")

    def test_replay_restores_staggered_episodes_exactly(self):
        cfg = support.tiny_config()
        cfg["env"]["episode_length_s"] = 4.0
        cfg["env"]["settle"]["share"] = 0.5  # the replay settles the episodes that began settled
        cfg["env"]["command_accel"] = 1.0    # and ramps their commands as they were
        env = support.teacher_env(cfg, 1)
        env.reset_all()
        actions = np.random.default_rng(2)
        n = env.num_worlds
        for step in range(60):
            env.step(actions.normal(0.0, 0.3, size=(n, 12)).astype(np.float32))
            if step % 7 == 3:  # new episodes for some worlds: ages differ at the checkpoint
                env._new_episodes(np.flatnonzero(actions.random(n) < 0.4))
        ages = env.age.copy()
        self.assertGreater(len(set(ages.tolist())), 2)
        self.assertTrue(0 < np.count_nonzero(env.settle_s) < n, env.settle_s)
        state = env.state_dict()
        replayed = support.teacher_env(cfg, 99)
        replayed.rng.bit_generator.state = env.rng.bit_generator.state
        obs = replayed.load_state_dict(state)  # raises if the replay's observation bits differ
        self.assertEqual(obs.tobytes(), env.obs.tobytes())
        for step in range(40):
            a = actions.normal(0.0, 0.3, size=(n, 12)).astype(np.float32)
            x = env.step(a)
            y = replayed.step(a)
            self.assertEqual(x[0].tobytes(), y[0].tobytes(), f"observation after {step + 1} steps")
            self.assertEqual(x[1].tobytes(), y[1].tobytes(), f"reward after {step + 1} steps")
            self.assertEqual(env.env.q.tobytes(), replayed.env.q.tobytes())


if __name__ == "__main__":
    unittest.main()
