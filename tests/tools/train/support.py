"""Shared set-up of the tools/train tests: arguments, paths, the tiny configuration, the CLI.

Every test script is run as  SCRIPT MODULE_DIR BURROW_INFER WORK_DIR [unittest args]  with
MODULE_DIR the directory of burrow_sim_py and WORK_DIR a scratch directory of its own.
"""

import os
import shutil
import subprocess
import sys

MODULE_DIR, INFER, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
del sys.argv[1:4]  # the rest is for unittest
os.makedirs(WORK, exist_ok=True)
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
TEACHER = os.path.join(REPO, "tools", "train", "teacher.py")
TINY = os.path.join(REPO, "tools", "train", "configs", "teacher_tiny.yaml")
WALKER = os.path.join(REPO, "config", "policies", "go2_robot_lab")
sys.path.insert(0, os.path.join(REPO, "tools"))
sys.path.insert(0, MODULE_DIR)
os.environ["BURROW_SIM_PY"] = MODULE_DIR
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from train import bundle, config  # noqa: E402
from train.env import TeacherEnv, import_batch_env  # noqa: E402


def teacher_env(cfg, rng_seed):
    """A TeacherEnv of `cfg` (not yet reset) on the built batch environment, its draws from rng_seed."""
    return TeacherEnv(cfg, bundle.load_bundle(cfg["warm_start"]), bundle.observation_spec(cfg),
                      np.random.default_rng(rng_seed), import_batch_env(MODULE_DIR))


def fresh_dir(name):
    path = os.path.join(WORK, name)
    shutil.rmtree(path, ignore_errors=True)
    return path


def tiny_config():
    return config.load(TINY)


def _run(script, args):
    """Runs a tools/train script with `args`; returns its stdout, raises with stderr on failure."""
    result = subprocess.run([sys.executable, script, "--sim-module", MODULE_DIR, *args], capture_output=True,
                            text=True)
    if result.returncode != 0:
        raise AssertionError(f"{os.path.basename(script)} {' '.join(args)} failed ({result.returncode}):\n"
                             f"{result.stderr}")
    return result.stdout


def teacher(*args):
    """Runs tools/train/teacher.py with `args`; returns its stdout, raises with stderr on failure."""
    return _run(TEACHER, args)


STUDENT = os.path.join(REPO, "tools", "train", "student.py")
STUDENT_TINY = os.path.join(REPO, "tools", "train", "configs", "student_tiny.yaml")


def student(*args):
    """Runs tools/train/student.py with `args`; returns its stdout, raises with stderr on failure."""
    return _run(STUDENT, args)


def tiny_teacher():
    """A tiny teacher run (teacher_tiny.yaml) in WORK/teacher, trained once per test process."""
    path = os.path.join(WORK, "teacher")
    if not os.path.exists(os.path.join(path, "checkpoints")):
        shutil.rmtree(path, ignore_errors=True)
        teacher("train", "--config", TINY, "--out", path, "--quiet")
    return path
