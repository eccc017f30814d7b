"""The training log (RUN_DIR/log.jsonl, one JSON object per iteration), the progress bar on stderr
and the plots written into RUN_DIR/plots/ at the end of a run.

Fields that measure the machine rather than the training (TIMING_FIELDS) are the only ones a
resumed run may reproduce differently.
"""

import json
import math
import os
import sys
import time

import numpy as np

TIMING_FIELDS = ("wall_s", "rollout_s", "update_s", "env_steps_per_s")
LOG = "log.jsonl"


def log_path(run_dir):
    return os.path.join(run_dir, LOG)


def read(run_dir):
    path = log_path(run_dir)
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def truncate(run_dir, iterations):
    """Keeps the first `iterations` records (a resumed run rewrites what followed its checkpoint)."""
    records = read(run_dir)[:iterations]
    with open(log_path(run_dir), "w") as f:
        for record in records:
            f.write(json.dumps(record) + "\n")


def append(run_dir, record):
    with open(log_path(run_dir), "a") as f:
        f.write(json.dumps(record) + "\n")


def progress_tail(record):
    """The end of a training loop's progress line: curriculum level, episode success, speed."""
    rate = record["success"] / record["episodes"] if record["episodes"] else float("nan")
    return f"lvl {record['mean_level']:.2f} succ {rate:.2f} {record['env_steps_per_s']:.0f} st/s"


class ProgressBar:
    """One line on stderr, rewritten in place on a terminal, else printed every `every_s` seconds."""

    def __init__(self, total, start, every_s=30.0, label="teacher"):
        self.label = label
        self.total = total
        self.start_iteration = start
        self.started = time.monotonic()
        self.tty = sys.stderr.isatty()
        self.every_s = every_s
        self.last_print = -math.inf

    def update(self, iteration, text):
        done = iteration - self.start_iteration
        elapsed = time.monotonic() - self.started
        eta = elapsed / done * (self.total - iteration) if done else 0.0
        width = 24
        filled = int(width * iteration / max(1, self.total))
        line = (f"{self.label} [{'#' * filled}{'.' * (width - filled)}] {iteration}/{self.total} "
                f"{text} eta {int(eta) // 3600}:{int(eta) % 3600 // 60:02d}:{int(eta) % 60:02d}")
        if self.tty:
            sys.stderr.write("\r" + line + "\033[K")
            if iteration == self.total:
                sys.stderr.write("\n")
        elif time.monotonic() - self.last_print >= self.every_s or iteration == self.total:
            sys.stderr.write(line + "\n")
            self.last_print = time.monotonic()
        sys.stderr.flush()


def _rolling(values, window):
    values = np.asarray(values, np.float64)
    if len(values) < 2:
        return values
    window = max(1, min(window, len(values)))
    kernel = np.ones(window) / window
    return np.convolve(values, kernel, mode="valid")


def plot(run_dir):
    """Writes the run's plots (PNG) into RUN_DIR/plots/; returns their paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    records = read(run_dir)
    if not records:
        return []
    out_dir = os.path.join(run_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    it = np.array([r["iteration"] for r in records])
    window = max(1, len(records) // 50)
    written = []

    def save(fig, name):
        path = os.path.join(out_dir, name)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    axes[0, 0].plot(it, [r["reward"] for r in records])
    axes[0, 0].set_title("reward per step (weighted, all worlds)")
    axes[0, 1].set_prop_cycle(color=plt.cm.tab20.colors)  # one colour per term
    for name in records[-1]["weighted_terms"]:
        axes[0, 1].plot(it, [r["weighted_terms"][name] for r in records], label=name)
    axes[0, 1].set_title("weighted reward terms per step")
    axes[0, 1].legend(fontsize=6, ncol=2)
    axes[1, 0].plot(it, [r["mean_level"] for r in records])
    axes[1, 0].set_title("mean curriculum level")
    histogram = np.array([r["level_histogram"] for r in records], np.float64)
    axes[1, 1].imshow(histogram.T, aspect="auto", origin="lower", extent=[it[0], it[-1] + 1, -0.5,
                                                                          histogram.shape[1] - 0.5])
    axes[1, 1].set_title("worlds per level")
    for ax in axes.flat:
        ax.set_xlabel("iteration")
    save(fig, "reward_curriculum.png")

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    radii = sorted({float(r) for rec in records for r in rec["episodes_by_radius"]})
    for radius in radii:
        ended = np.array([rec["episodes_by_radius"].get(f"{radius:.2f}", [0, 0, 0])[0] for rec in records], float)
        success = np.array([rec["episodes_by_radius"].get(f"{radius:.2f}", [0, 0, 0])[1] for rec in records], float)
        w = max(window, 5)
        rate = _rolling(success, w) / np.maximum(_rolling(ended, w), 1e-9)
        axes[0].plot(it[len(it) - len(rate):], rate, label=f"r {radius:.2f} m")
    axes[0].set_title(f"episode success (reached up x v x T), rolling over {max(window, 5)} iterations")
    axes[0].set_ylim(-0.02, 1.02)
    axes[0].legend(fontsize=7)
    axes[1].plot(it, [r["env_steps_per_s"] for r in records], label="env steps/s (rollout)")
    axes[1].set_title("environment steps per second")
    for ax in axes:
        ax.set_xlabel("iteration")
    save(fig, "success_speed.png")

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, key in zip(axes, ("value_loss", "kl", "learning_rate")):
        ax.plot(it, [r["ppo"][key] for r in records])
        ax.set_title(key)
        ax.set_xlabel("iteration")
        if key != "kl":
            ax.set_yscale("log")
    save(fig, "ppo.png")
    return written
