"""Checkpoints in RUN_DIR/checkpoints/: everything a resumed run needs to continue bit for bit —
networks, optimiser, learning rate, the torch and numpy random states, the environment's episodes
(env.TeacherEnv.state_dict) and the counters. Written to a temporary file and renamed, so an
interruption while writing leaves the previous checkpoint intact; the newest few are kept.
"""

import glob
import os

import torch

NAME = "iter_{:06d}.pt"


def directory(run_dir):
    return os.path.join(run_dir, "checkpoints")


def save(run_dir, state, keep):
    folder = directory(run_dir)
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, NAME.format(state["iteration"]))
    temporary = path + ".tmp"
    torch.save(state, temporary)
    os.replace(temporary, path)
    for old in sorted(glob.glob(os.path.join(folder, "iter_*.pt")))[:-keep]:
        os.remove(old)
    return path


def latest(run_dir):
    """Path of the newest checkpoint in run_dir, or None."""
    found = sorted(glob.glob(os.path.join(directory(run_dir), "iter_*.pt")))
    return found[-1] if found else None


def load(path):
    return torch.load(path, map_location="cpu")
