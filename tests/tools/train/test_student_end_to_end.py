#!/usr/bin/python3
"""The tiny distillation end to end: a tiny teacher trained here, DAgger with depth (finite losses
logged every iteration, beta decaying to 0, the plot), the student learns (a fixed batch's loss
falls), the exported bundle has no privileged input, loads through burrow's bundle loader and its
three graphs in burrow's engine match torch within 1e-4; eval writes its table.

Usage: test_student_end_to_end.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import math
import os
import unittest

import numpy as np
import torch

import support
from export_policy import run_engine
from train import dagger, student_export, training_log
from train.env import import_batch_env


class EndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.teacher = support.tiny_teacher()
        cls.run_dir = support.fresh_dir("student")
        support.student("train", "--teacher", cls.teacher, "--config", support.STUDENT_TINY, "--out", cls.run_dir,
                        "--quiet")
        cls.records = training_log.read(cls.run_dir)
        cls.cfg = dagger.load_config(support.STUDENT_TINY)

    def test_log_and_plot(self):
        self.assertEqual(len(self.records), self.cfg["train"]["iterations"])
        for r in self.records:
            for key in ("loss", "action_loss", "latent_loss", "first_loss", "last_loss", "rollout_action_mse"):
                self.assertTrue(math.isfinite(r[key]) and r[key] >= 0.0, (r["iteration"], key, r[key]))
            self.assertGreater(r["env_steps_per_s"], 0.0)
        self.assertEqual(self.records[0]["beta"], 1.0)
        self.assertEqual(self.records[0]["teacher_fraction"], 1.0)
        self.assertEqual(self.records[-1]["beta"], 0.0)
        self.assertEqual(self.records[-1]["teacher_fraction"], 0.0)
        self.assertTrue(os.path.exists(os.path.join(self.run_dir, "plots", "student.png")))

    def test_student_learns_the_teacher(self):
        """A few steps on one fixed batch of the run's buffer bring its loss down: the gradient reaches
        encoder, head and actor through the unrolled sequences."""
        student, state = dagger.load_student(self.run_dir)
        student.train()
        buffer = dagger.SequenceBuffer(16, self.cfg["dagger"]["steps_per_iteration"], 1)
        buffer.data = {k: np.asarray(v) for k, v in state["state"]["buffer"]["data"].items()}
        buffer.size = len(buffer.data["hidden0"])
        batch = buffer.batch(np.arange(buffer.size))
        self.assertTrue(bool((batch["frame_slot"] >= 0).any()))  # depth frames are in the data
        before = [p.detach().clone() for p in student.encoder.parameters()]
        optimizer = torch.optim.Adam(student.parameters(), lr=1e-3)
        losses = []
        for _ in range(15):
            total, _, _ = dagger.sequence_loss(student, batch, 0.1)
            optimizer.zero_grad()
            total.backward()
            optimizer.step()
            losses.append(float(total))
        self.assertLess(losses[-1], 0.5 * losses[0], losses)
        self.assertFalse(all(torch.equal(a, b) for a, b in zip(before, student.encoder.parameters())))

    def test_export_matches_torch_in_burrows_engine(self):
        bundle = support.fresh_dir("student_bundle")
        support.student("export", self.run_dir, "--out", bundle, "--infer", support.INFER)
        with open(os.path.join(bundle, "policy.yaml")) as f:
            text = f.read()
        self.assertNotIn("privileged", text)
        loaded = import_batch_env(support.MODULE_DIR).DepthPreprocessor(bundle, os.path.join(
            support.REPO, "config", "robots", "go2", "robot.yaml"))
        self.assertEqual(tuple(loaded.camera_size), (424, 240))  # the robot's D435, not the training camera
        # Independently of the export's own check: the run's last weights against the written graphs.
        student, state = dagger.load_student(self.run_dir)
        worst = 0.0
        for model, inputs, outputs, function, cases in student_export.graph_cases(
                student, state["state"]["buffer"]["data"], count=3, seed=7):
            got = run_engine(support.INFER, os.path.join(bundle, model), inputs, outputs, cases)
            self.assertEqual(len(got), len(cases))
            for case, engine in zip(cases, got):
                with torch.no_grad():
                    expected = [t.numpy().ravel() for t in function(*[torch.from_numpy(x) for x in case])]
                for e, g in zip(expected, engine):
                    self.assertEqual(e.shape, g.shape, model)
                    worst = max(worst, float(np.max(np.abs(e - g))))
        self.assertLess(worst, 1e-4)
        # The exported weights are the trained ones, not the initial ones of the run's training bundle.
        case = cases[0]
        trained = run_engine(support.INFER, os.path.join(bundle, "actor.onnx"), inputs, outputs, [case])
        initial = run_engine(support.INFER, os.path.join(self.run_dir, "training_bundle", "actor.onnx"), inputs,
                             outputs, [case])
        self.assertFalse(np.array_equal(trained[0][0], initial[0][0]))

    def test_eval(self):
        out = os.path.join(support.WORK, "student_eval.json")
        text = support.student("eval", self.run_dir, "--quiet", "--out", out)
        self.assertIn("| 0.40 | 0 |", text)
        self.assertTrue(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
