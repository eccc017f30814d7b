#!/usr/bin/python3
"""The training configuration's `extends`: a file merged over the one it names, free mappings key by
key, errors naming the file at fault; and the shipped teacher's stage config resolves to the run it
records.

Usage: test_config.py MODULE_DIR BURROW_INFER WORK_DIR
"""

import glob
import os
import textwrap
import unittest

import yaml

import support
from train import config, dagger

CONFIGS = os.path.join(support.REPO, "tools", "train", "configs")


def write(name, text):
    path = os.path.join(support.WORK, name)
    with open(path, "w") as f:
        f.write(textwrap.dedent(text))
    return path


class ExtendsTest(unittest.TestCase):
    def setUp(self):
        write("base.yaml", """\
            seed: 1
            env:
              num_worlds: 64
              scenario_overrides: {physics: {timestep: 0.002, solver: cg}, pushes: {interval_s: 8.0}}
              randomisation: {ground_friction: [0.6, 2.0], added_base_mass: [0.0, 3.0]}
            curriculum: {radius: [0.4, 0.2], levels: 8}
            """)

    def test_a_file_overrides_the_keys_it_names_and_keeps_the_rest(self):
        cfg = config.load(write("child.yaml", """\
            extends: base.yaml
            seed: 2
            env:
              scenario_overrides: {physics: {timestep: 0.005}, camera: {enabled: false}}
              randomisation: {added_base_mass: [0.0, 1.0]}
            curriculum: {radius: [0.5, 0.2]}
            """))
        self.assertEqual(cfg["seed"], 2)
        self.assertEqual(cfg["env"]["num_worlds"], 64)
        self.assertEqual(cfg["curriculum"]["radius"], [0.5, 0.2])
        self.assertEqual(cfg["curriculum"]["levels"], 8)
        self.assertEqual(cfg["env"]["scenario_overrides"],
                         {"physics": {"timestep": 0.005, "solver": "cg"}, "pushes": {"interval_s": 8.0},
                          "camera": {"enabled": False}})
        self.assertEqual(cfg["env"]["randomisation"], {"ground_friction": [0.6, 2.0], "added_base_mass": [0.0, 1.0]})
        self.assertEqual(cfg["ppo"], config.DEFAULTS["ppo"])  # set in neither: the defaults

    def test_chains_resolve_outermost_last(self):
        write("middle.yaml", "extends: base.yaml\nseed: 2\nenv: {threads: 1}\n")
        cfg = config.load(write("outer.yaml", "extends: middle.yaml\nseed: 3\n"))
        self.assertEqual((cfg["seed"], cfg["env"]["threads"], cfg["env"]["num_worlds"]), (3, 1, 64))

    def test_the_base_is_found_beside_the_file_not_in_the_working_directory(self):
        os.makedirs(os.path.join(support.WORK, "sub"), exist_ok=True)
        write("sub/base.yaml", "seed: 7\n")
        cwd = os.getcwd()
        os.chdir(support.REPO)
        try:
            self.assertEqual(config.load(write("sub/child.yaml", "extends: base.yaml\n"))["seed"], 7)
        finally:
            os.chdir(cwd)

    def test_a_cycle_is_refused_naming_the_files(self):
        write("a.yaml", "extends: b.yaml\n")
        write("b.yaml", "extends: a.yaml\n")
        with self.assertRaisesRegex(config.ConfigError, r"a\.yaml: extends itself \(.*a\.yaml -> .*b\.yaml -> .*a\.yaml\)"):
            config.load(os.path.join(support.WORK, "a.yaml"))

    def test_a_missing_base_is_named(self):
        with self.assertRaisesRegex(config.ConfigError, r"nowhere\.yaml: cannot read"):
            config.load(write("orphan.yaml", "extends: nowhere.yaml\n"))

    def test_an_error_in_the_base_names_the_base(self):
        write("bad_base.yaml", "ppo: {clp: 0.2}\n")
        with self.assertRaisesRegex(config.ConfigError, r"bad_base\.yaml: ppo\.clp: unknown key"):
            config.load(write("good_child.yaml", "extends: bad_base.yaml\n"))

    def test_a_wrong_type_over_the_base_is_refused(self):
        with self.assertRaisesRegex(config.ConfigError, r"child_bad\.yaml: env\.num_worlds: expected an integer"):
            config.load(write("child_bad.yaml", "extends: base.yaml\nenv: {num_worlds: 2.5}\n"))
        with self.assertRaisesRegex(config.ConfigError, r"child_list\.yaml: extends: expected a file name"):
            config.load(write("child_list.yaml", "extends: [base.yaml]\n"))


class ShippedConfigsTest(unittest.TestCase):
    def test_every_config_loads(self):
        teachers = glob.glob(os.path.join(CONFIGS, "teacher*.yaml"))
        students = glob.glob(os.path.join(CONFIGS, "student*.yaml"))
        self.assertGreaterEqual(len(teachers), 8)
        for path in teachers:
            config.load(path)
        for path in students:
            dagger.load_config(path)

    def test_stage_eight_resolves_to_the_shipped_teachers_config(self):
        """teacher_stuck.yaml extends stages seven to three: resolved, it is the run config the
        shipped bundle records (what a rerun of the README's commands trains)."""
        with open(os.path.join(support.REPO, "config", "policies", "go2_pipe_teacher", "config.yaml")) as f:
            shipped = config.complete(yaml.safe_load(f), "go2_pipe_teacher/config.yaml")
        self.assertEqual(config.load(os.path.join(CONFIGS, "teacher_stuck.yaml")), shipped)


if __name__ == "__main__":
    unittest.main()
