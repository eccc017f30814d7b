#!/usr/bin/python3
"""tools/train/teacher.py end to end on the tiny configuration: train (every logged term finite,
curriculum and episodes accounted for, plots written), evaluate a run and its bundle alike, export
a bundle whose ONNX burrow's engine (burrow-infer) runs like torch within 1e-5, whose policy.yaml
declares what the graph reads, and from which a new run starts where the old one ended.

Usage: test_teacher_end_to_end.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import json
import math
import os
import subprocess
import unittest

import numpy as np
import torch
import yaml

import support
from train import bundle, checkpoint, trainer, training_log
from train.model import ActorGraph, Teacher

ITERATIONS = 6


class TeacherEndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.run_dir = support.fresh_dir("end_to_end")
        support.teacher("train", "--config", support.TINY, "--out", cls.run_dir, "--quiet")
        cls.records = training_log.read(cls.run_dir)
        cls.cfg = support.tiny_config()

    def test_log_has_every_iteration_with_finite_terms(self):
        self.assertEqual([r["iteration"] for r in self.records], list(range(1, ITERATIONS + 1)))
        for record in self.records:
            for name, value in list(record["terms"].items()) + list(record["weighted_terms"].items()):
                self.assertTrue(math.isfinite(value), f"iteration {record['iteration']}: {name} = {value}")
            for name, value in record["ppo"].items():
                self.assertTrue(math.isfinite(value), f"iteration {record['iteration']}: ppo {name} = {value}")
            self.assertTrue(math.isfinite(record["reward"]))
            self.assertEqual(sum(record["level_histogram"]), self.cfg["env"]["num_worlds"])
            self.assertGreater(record["env_steps_per_s"], 0.0)
        # Every configured term is logged, and a weighted term is its raw mean x weight x period.
        first = self.records[0]
        period = 1.0 / 50.0
        for name, weight in self.cfg["rewards"]["weights"].items():
            self.assertAlmostEqual(first["weighted_terms"][name], first["terms"][name] * weight * period, places=9)
        # The tiny episodes last 1 s = 50 steps: every world ends one within the 96 steps run.
        self.assertGreaterEqual(sum(r["episodes"] for r in self.records), self.cfg["env"]["num_worlds"])
        for record in self.records:
            by_level = sum(v[0] for v in record["episodes_by_level"].values())
            self.assertEqual(by_level, record["episodes"])
        # The critic warms up alone first, then the actor learns.
        self.assertFalse(self.records[0]["train_actor"])
        self.assertTrue(self.records[-1]["train_actor"])

    def test_plots_written(self):
        for name in ("reward_curriculum.png", "success_speed.png", "ppo.png"):
            path = os.path.join(self.run_dir, "plots", name)
            self.assertGreater(os.path.getsize(path), 1000, path)

    def test_run_dir_refuses_a_second_run_without_resume(self):
        with self.assertRaises(AssertionError):
            support.teacher("train", "--config", support.TINY, "--out", self.run_dir, "--quiet")

    def test_config_errors_name_the_key(self):
        bad = os.path.join(support.WORK, "bad.yaml")
        for text, message in (("ppo: {clp: 0.2}", "ppo.clp: unknown key"),
                              ("ppo: {epochs: 2.5}", "ppo.epochs: expected an integer"),
                              ("rewards: {weights: {speed: 1.0}}", "unknown term(s) ['speed']")):
            with open(bad, "w") as f:
                f.write(text + "\n")
            with self.assertRaises(AssertionError) as failure:
                support.teacher("train", "--config", bad, "--out", support.fresh_dir("bad"), "--quiet")
            self.assertIn(message, str(failure.exception))

    def test_an_unreadable_config_is_named(self):
        missing = os.path.join(support.WORK, "no-such-config.yaml")
        broken = os.path.join(support.WORK, "broken.yaml")
        with open(broken, "w") as f:
            f.write("ppo: {epochs: [\n")
        for path, message in ((missing, "no-such-config.yaml: cannot read (No such file or directory)"),
                              (broken, "broken.yaml: not YAML")):
            with self.assertRaises(AssertionError) as failure:
                support.teacher("train", "--config", path, "--out", support.fresh_dir("bad"), "--quiet")
            self.assertIn(message, str(failure.exception))
            self.assertNotIn("Traceback", str(failure.exception))

    def test_export_matches_torch_in_burrows_engine(self):
        out = support.fresh_dir("bundle")
        support.teacher("export", self.run_dir, "--out", out, "--infer", support.INFER)
        state = checkpoint.load(checkpoint.latest(self.run_dir))
        model = Teacher(bundle.PROPRIO, bundle.privileged_size(self.cfg), self.cfg["model"])
        model.load_state_dict(state["model"])
        graph = ActorGraph(model).eval()
        size = bundle.PROPRIO + bundle.privileged_size(self.cfg)
        rng = np.random.default_rng(5)
        observations = np.concatenate([np.asarray(state["env"]["obs"], np.float32),
                                       rng.normal(0.0, 0.5, size=(4, size)).astype(np.float32)])
        inputs = os.path.join(out, "in.json")
        outputs = os.path.join(out, "out.json")
        with open(inputs, "w") as f:
            json.dump({"cases": [{"inputs": {"obs": {"shape": [1, size], "data": o.tolist()}}} for o in observations]},
                      f)
        subprocess.run([support.INFER, "run", "--model", os.path.join(out, "policy.onnx"), "--inputs", inputs,
                        "--outputs", outputs], check=True, capture_output=True)
        with open(outputs) as f:
            got = np.array([c["outputs"]["actions"]["data"] for c in json.load(f)["cases"]], np.float32)
        with torch.no_grad():
            expected = graph(torch.from_numpy(observations)).numpy()
        self.assertEqual(got.shape, (len(observations), 12))
        np.testing.assert_allclose(got, expected, rtol=1e-5, atol=1e-5)
        # The trained actions are not the zero function (the comparison means something).
        self.assertGreater(float(np.abs(expected).max()), 0.05)

        with open(os.path.join(out, "policy.yaml")) as f:
            policy = yaml.safe_load(f)
        terms = policy["observations"][0]["terms"]
        privileged = [t["quantity"] for t in terms if t["type"] == "privileged"]
        self.assertEqual(privileged, bundle.PRIVILEGED_ORDER)
        self.assertEqual(yaml.safe_load(bundle.PROPRIO_TERMS), terms[:len(terms) - len(privileged)])
        self.assertTrue(policy["privileged"]["simulation_only"])
        self.assertEqual(policy["privileged"]["scan_x"], self.cfg["env"]["scan_x"])
        self.assertEqual(policy["privileged"]["scan_y"], self.cfg["env"]["scan_y"])
        self.assertEqual(policy["stages"][0]["inputs"], {"obs": "observation.policy"})
        info = subprocess.run([support.INFER, "inspect", os.path.join(out, "policy.onnx"), "--json"], check=True,
                              capture_output=True, text=True)
        signature = json.loads(info.stdout)
        self.assertEqual(signature["inputs"][0]["shape"], [1, size])
        self.assertEqual(signature["outputs"][0]["shape"], [1, 12])
        with open(os.path.join(out, "README.md")) as f:
            readme = f.read()
        self.assertIn(f"| iterations | {ITERATIONS} ", readme)
        self.assertTrue(os.path.exists(os.path.join(out, "LICENSE-rl_sar")))

        # The bundle evaluates exactly as the run it came from (same weights, same observation terms).
        support.teacher("eval", self.run_dir, "--quiet", "--out", os.path.join(out, "run_eval.json"))
        support.teacher("eval", out, "--config", support.TINY, "--quiet", "--out", os.path.join(out, "eval.json"))
        with open(os.path.join(out, "run_eval.json")) as f:
            from_run = json.load(f)
        with open(os.path.join(out, "eval.json")) as f:
            from_bundle = json.load(f)
        self.assertEqual(from_run, from_bundle)
        self.assertEqual(len(from_run), len(self.cfg["eval"]["radii"]) * len(self.cfg["eval"]["obstacles"]))
        self.assertEqual(from_run[0]["trials"], self.cfg["eval"]["trials"])

        # A new run can go on from the bundle: its iteration-0 teacher acts as the exported one.
        cfg = support.tiny_config()
        cfg["warm_start"] = out
        _, _, _, restarted, _, _ = trainer.build(cfg, support.MODULE_DIR)
        with torch.no_grad():
            np.testing.assert_array_equal(restarted.action_mean(torch.from_numpy(observations)).numpy(), expected)


if __name__ == "__main__":
    unittest.main()
