"""Checkpoints in RUN_DIR/checkpoints/: everything a resumed run needs to continue bit for bit —
networks, optimiser, learning rate, the torch and numpy random states, the environment's episodes
(env.TeacherEnv.state_dict) and the counters. Written to a temporary file and renamed, so an
interruption while writing leaves the previous checkpoint intact; the newest few are kept.
"""

import glob
import os
import signal
import time

import torch

from . import config as config_module
from . import training_log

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


def open_run(run_dir, cfg, resume, tool):
    """Prepares run_dir for `tool` ("teacher", "student"): a new run refuses a directory that holds
    one; a resumed run loads its newest checkpoint and refuses a config that differs from the saved
    one in anything but `train:`. Writes run_dir/config.yaml. Returns (config, the checkpoint loaded
    or None, its path or None)."""
    os.makedirs(run_dir, exist_ok=True)
    config_file = os.path.join(run_dir, "config.yaml")
    last = latest(run_dir)
    saved = None
    if resume:
        if last is None:
            raise SystemExit(f"{tool}: nothing to resume in {run_dir} (no checkpoints/)")
        saved = load(last)
        stored = saved["config"]
        if cfg is not None and {k: v for k, v in cfg.items() if k != "train"} != \
                {k: v for k, v in stored.items() if k != "train"}:
            raise SystemExit(f"{tool}: the config differs from the run's {config_file} (only train: may change)")
        cfg = cfg or stored
    elif last is not None or os.path.exists(training_log.log_path(run_dir)):
        raise SystemExit(f"{tool}: {run_dir} already holds a run; pass --resume to continue it")
    with open(config_file, "w") as f:
        f.write(config_module.dump(cfg))
    return cfg, saved, last


class Schedule:
    """When a training loop writes a checkpoint and stops: every `checkpoint_minutes` of wall time, at
    the last iteration, at `stop_at`, and after SIGINT / SIGTERM (which finish the iteration, write a
    checkpoint and stop). restore() puts the previous signal handlers back."""

    def __init__(self, checkpoint_minutes, total, stop_at=None):
        self.interval_s = 60.0 * checkpoint_minutes
        self.total = total
        self.stop_at = stop_at
        self.requested = False
        self.last = time.monotonic()
        self.previous = {s: signal.signal(s, self._handle) for s in (signal.SIGINT, signal.SIGTERM)}

    def _handle(self, signum, frame):
        self.requested = True

    def stopping(self, iteration):
        return self.requested or iteration == self.stop_at

    def save_if_due(self, iteration, run_dir, make_state, keep):
        """Writes the checkpoint make_state() when one is due after `iteration`; its path, else None."""
        if not (time.monotonic() - self.last >= self.interval_s or iteration == self.total or self.stopping(iteration)):
            return None
        path = save(run_dir, make_state(), keep)
        self.last = time.monotonic()
        return path

    def restore(self):
        for s, handler in self.previous.items():
            signal.signal(s, handler)
