#!/usr/bin/python3
"""model.initial_weights: a new run starts every network (encoder, actor, critic, action std) from
another run's newest checkpoint, with a fresh optimiser, curriculum and episodes — the way to
fine-tune a run in a changed world or config, where --resume refuses. A checkpoint whose networks
do not fit the config, or a path without checkpoints, is an error naming the key and the path.

Usage: test_teacher_initial_weights.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import copy
import os
import unittest

import torch
import yaml

import support
from pipe_student import folded_description
from train import checkpoint, config, trainer


class InitialWeights(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.source = support.fresh_dir("source")
        support.teacher("train", "--config", support.TINY, "--out", cls.source, "--quiet", "--stop-at", "3")
        cls.saved = checkpoint.load(checkpoint.latest(cls.source))["model"]

    def test_every_network_starts_from_the_runs_checkpoint(self):
        cfg = copy.deepcopy(support.tiny_config())
        cfg["model"]["initial_weights"] = self.source
        model = trainer.build(cfg, support.MODULE_DIR)[3]
        state = model.state_dict()
        self.assertEqual(sorted(state), sorted(self.saved))
        for name, value in self.saved.items():
            self.assertTrue(torch.equal(state[name], value), name)
        # ... which is not where the warm start would have put them (the trained critic, the std).
        warm = trainer.build(support.tiny_config(), support.MODULE_DIR)[3].state_dict()
        self.assertTrue(any(not torch.equal(warm[name], value) for name, value in self.saved.items()))

    def test_a_run_from_them_trains(self):
        run = support.fresh_dir("fine_tuned")
        cfg_path = os.path.join(support.WORK, "initial_weights.yaml")
        cfg = copy.deepcopy(support.tiny_config())
        cfg["model"]["initial_weights"] = self.source
        cfg["train"]["iterations"] = 2
        with open(cfg_path, "w") as f:
            f.write(config.dump(cfg))
        support.teacher("train", "--config", cfg_path, "--out", run, "--quiet")
        self.assertEqual(checkpoint.load(checkpoint.latest(run))["iteration"], 2)
        # Its bundle's README says where the networks came from, not "fresh critic".
        bundle = support.fresh_dir("fine_tuned_bundle")
        support.teacher("export", run, "--out", bundle, "--infer", support.INFER)
        with open(os.path.join(bundle, "README.md")) as f:
            warm = next(line for line in f if line.startswith("| warm start |"))
        self.assertIn(f"every network and the action std from `{self.source}`", warm)
        self.assertNotIn("fresh critic", warm)
        with open(os.path.join(bundle, "policy.yaml")) as f:  # and so does its description
            description = " ".join(yaml.safe_load(f)["description"].split())
        self.assertIn(f"every network from {self.source}", description)
        self.assertNotIn("warm-started", description)

    def test_a_description_folds_back_to_itself_hyphenated_paths_and_all(self):
        text = ("Pipe teacher trained by tools/train/teacher.py (2 PPO iterations, every network from "
                "/work/ci-clone4/build/tests/train/teacher_initial_weights/source-with-hyphens). " * 2)
        folded = yaml.safe_load("description: >-\n" + folded_description(text.strip()))
        self.assertEqual(folded["description"], text.strip())

    def test_networks_of_another_shape_name_the_key_and_the_checkpoint(self):
        cfg = copy.deepcopy(support.tiny_config())
        cfg["model"]["initial_weights"] = self.source
        cfg["model"]["actor_hidden"] = [16]
        with self.assertRaisesRegex(config.ConfigError, r"model\.initial_weights: .*iter_\d+\.pt: its networks do "
                                                        r"not fit this config's model"):
            trainer.build(cfg, support.MODULE_DIR)

    def test_a_directory_without_checkpoints_is_an_error(self):
        empty = support.fresh_dir("empty")
        os.makedirs(empty)
        cfg = copy.deepcopy(support.tiny_config())
        cfg["model"]["initial_weights"] = empty
        with self.assertRaisesRegex(config.ConfigError, r"model\.initial_weights: .*empty: neither a checkpoint"):
            trainer.build(cfg, support.MODULE_DIR)


if __name__ == "__main__":
    unittest.main()
