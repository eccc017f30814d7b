#!/usr/bin/python3
"""Distillation checkpoints resume bit for bit: N iterations straight equal N/2, stop, resume, N/2
(student, optimiser, random streams, environment episodes, the student's recurrent state and depth
preprocessors, the replay buffer, and the log, timing fields aside).

Usage: test_student_resume.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import os
import unittest

import torch

import support
from test_teacher_resume import assert_same_state, without_timing
from train import checkpoint, dagger, training_log


class Resume(unittest.TestCase):
    def test_straight_equals_stop_and_resume(self):
        teacher = support.tiny_teacher()
        straight = support.fresh_dir("student_straight")
        resumed = support.fresh_dir("student_resumed")
        common = ["--teacher", teacher, "--config", support.STUDENT_TINY, "--quiet"]
        support.student("train", *common, "--out", straight)
        # Stop after iteration 3: mid-episode (1 s episodes, 20-step iterations), beta still above 0.
        support.student("train", *common, "--out", resumed, "--stop-at", "3")
        self.assertEqual(len(training_log.read(resumed)), 3)
        support.student("train", "--out", resumed, "--resume", "--quiet")
        a = checkpoint.load(checkpoint.latest(straight))
        b = checkpoint.load(checkpoint.latest(resumed))
        self.assertEqual(a["iteration"], dagger.load_config(support.STUDENT_TINY)["train"]["iterations"])
        for key in ("iteration", "env_steps", "state", "pending"):
            assert_same_state(self, a[key], b[key], key)
        self.assertEqual(without_timing(training_log.read(straight)), without_timing(training_log.read(resumed)))
        # The student did change after the stop, so equality is not that of two untouched networks.
        stop = checkpoint.load(os.path.join(checkpoint.directory(resumed), "iter_000003.pt"))
        self.assertFalse(torch.equal(stop["state"]["student"]["actor.actor.0.weight"],
                                     a["state"]["student"]["actor.actor.0.weight"]))


if __name__ == "__main__":
    unittest.main()
