#!/usr/bin/python3
"""The student's depth inputs are the controller's: burrow_sim_py.DepthPreprocessor (policy/'s
DepthPreprocessor built from a bundle through burrow's loader) agrees with the independent numpy
reference tools/depth_reference.py on simulated pipe frames (noise, holes, delay), its errors name
the bundle and field, and every image a DAgger rollout puts into the replay buffer is what a fresh
preprocessor of the same bundle makes of the same simulator frames, bit for bit.

Usage: test_student_depth_input.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import os
import unittest
import warnings

import numpy as np

import support
import depth_reference
from train import config, dagger
from train.env import import_batch_env
from train.student_agent import DEPTH_UNIT_M

ROBOT = os.path.join(support.REPO, "config", "robots", "go2", "robot.yaml")


def tiny_run(name):
    cfg = dagger.load_config(support.STUDENT_TINY)
    cfg["teacher"] = support.tiny_teacher()
    # Noisier than the tiny config, so holes and noise reach the preprocessing.
    cfg["env"]["randomisation"]["camera_noise_per_m2"] = [0.05, 0.1]
    return dagger.Distillation(cfg, support.fresh_dir(name), support.MODULE_DIR)


class DepthInput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        warnings.filterwarnings("ignore")  # torch.onnx's export chatter (the training bundle)
        cls.sim = import_batch_env(support.MODULE_DIR)

    def test_binding_matches_reference_on_sim_frames(self):
        run = tiny_run("depth_reference")
        bundle = run.bundle_dir
        spec = depth_reference.spec_from_yaml_file(os.path.join(bundle, "policy.yaml"))
        env = run.env
        obs = env.reset_all()
        n = env.num_worlds
        binding = [self.sim.DepthPreprocessor(bundle, ROBOT) for _ in range(n)]
        reference = [depth_reference.Preprocessor(spec) for _ in range(n)]
        frames, holes, worst = 0, 0, 0.0
        hold = np.zeros((n, 12), np.float32)
        for _ in range(30):
            for w in np.flatnonzero(env.env.depth_fresh == 1):
                counts = np.array(env.env.depth[w])
                holes += int((counts == 0).sum())
                got = binding[w].process(counts, DEPTH_UNIT_M)
                want = reference[w].process(counts, DEPTH_UNIT_M)
                self.assertEqual(got.dtype, np.float32)
                self.assertEqual(got.shape, (58, 87))
                worst = max(worst, float(np.max(np.abs(got - want))))
                frames += 1
            obs, *_ = env.step(hold, auto_reset=False)
        self.assertGreaterEqual(frames, 4 * n)
        self.assertGreater(holes, 0)  # pixels nearer than min_range or beyond max_range read 0
        self.assertLess(worst, 1e-5)  # the golden tests' tolerance against the reference

    def test_errors_name_bundle_and_field(self):
        with self.assertRaisesRegex(ValueError, "policy.yaml: no `depth:` block"):
            self.sim.DepthPreprocessor(support.WALKER, ROBOT)
        with self.assertRaisesRegex(RuntimeError, "nowhere/policy.yaml"):
            self.sim.DepthPreprocessor(os.path.join(support.WORK, "nowhere"), ROBOT)
        run = tiny_run("depth_errors")
        pre = self.sim.DepthPreprocessor(run.bundle_dir, ROBOT)
        with self.assertRaisesRegex(ValueError, r"depth.camera is 106 x 60, the frame is 424 x 240"):
            pre.process(np.zeros((240, 424), np.uint16), DEPTH_UNIT_M)
        with self.assertRaisesRegex(ValueError, "depth_unit_m"):
            pre.process(np.zeros((60, 106), np.uint16), -1.0)

    def test_buffer_images_are_the_controllers(self):
        run = tiny_run("depth_buffer")
        seen = []  # (age, depth, depth_fresh, keep) as the rollout handed them to the student
        observe = run.observe

        def recording(obs, keep):
            env = run.env.env
            seen.append((run.env.age.copy(), np.array(env.depth), np.array(env.depth_fresh), np.array(keep)))
            return observe(obs, keep)
        run.observe = recording
        obs = run.env.reset_all()
        run.pending = run.observe(obs, np.ones(run.env.num_worlds, bool))
        chunks = []
        for _ in range(2):
            obs, chunk, _ = run.rollout(obs, 0.5)
            chunks.append(chunk)
        n, steps = run.env.num_worlds, run.steps
        checked = 0
        for w in range(n):
            pre = self.sim.DepthPreprocessor(run.bundle_dir, ROBOT)
            for k, (age, depth, fresh, keep) in enumerate(seen[:2 * steps]):
                if age[w] == 0:
                    pre.reset()
                if not (fresh[w] == 1 and keep[w]):
                    continue
                expected = pre.process(depth[w], DEPTH_UNIT_M)
                chunk, t = chunks[k // steps], k % steps
                slot = chunk["frame_slot"][w, t]
                self.assertGreaterEqual(slot, 0, (w, k))
                self.assertEqual(chunk["images"][w, slot].tobytes(), expected.tobytes(), (w, k))
                checked += 1
            for k in range(2 * steps):  # and no image where the student got none
                age, depth, fresh, keep = seen[k]
                if not (fresh[w] == 1 and keep[w]):
                    self.assertEqual(chunks[k // steps]["frame_slot"][w, k % steps], -1)
        self.assertGreater(checked, 2 * n)
        self.assertEqual(config.repo_path(dagger.ROBOT), ROBOT)


if __name__ == "__main__":
    unittest.main()
