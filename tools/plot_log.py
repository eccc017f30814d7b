#!/usr/bin/python3
"""Plot a burrow-controller run log (binary, docs/logging.md) as PNG files.

Writes into OUT_DIR (default: next to the log, <log>.plots/):
  joints.png      measured joint positions against their targets, per joint (SDK order)
  command.png     velocity command given to the policy, and the controller mode
  timing.png      cycle compute time and period histograms
  safety.png      safety interventions over time, one row per flag

Usage: tools/plot_log.py LOG [--out OUT_DIR]
"""

import argparse
import json
import os
import sys

import numpy as np


def read_log(path):
    """Returns (header dict, structured numpy array of records)."""
    with open(path, "rb") as f:
        magic = f.readline().decode("ascii", "replace").strip()
        if magic != "burrow-log 1":
            sys.exit(f"plot_log: {path}: not a burrow log (first line '{magic[:40]}')")
        header = json.loads(f.readline())
        dtype = np.dtype([(field["name"], "<" + field["type"], (field["count"],) if field["count"] > 1 else ())
                          for field in header["fields"]])
        if dtype.itemsize != header["record_bytes"]:
            sys.exit(f"plot_log: {path}: field list describes {dtype.itemsize} bytes, header says "
                     f"{header['record_bytes']}")
        data = f.read()
    whole = len(data) // dtype.itemsize
    if whole * dtype.itemsize != len(data):
        print(f"plot_log: {path}: ignoring a truncated last record", file=sys.stderr)
    return header, np.frombuffer(data[:whole * dtype.itemsize], dtype=dtype)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("log")
    parser.add_argument("--out", help="output directory (default <log>.plots)")
    args = parser.parse_args()
    header, rec = read_log(args.log)
    if len(rec) == 0:
        sys.exit(f"plot_log: {args.log}: no records")
    out = args.out or args.log + ".plots"
    os.makedirs(out, exist_ok=True)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes, safety_flags = header["modes"], header["safety_flags"]
    t = rec["time_s"] - rec["time_s"][0]
    joints = header.get("joints_sdk_order") or [f"joint {i}" for i in range(12)]
    title = f"{os.path.basename(args.log)} — policy {header.get('policy', '?')}"

    fig, axes = plt.subplots(4, 3, figsize=(14, 11), sharex=True)
    for i, ax in enumerate(axes.T.ravel()):
        ax.plot(t, rec["q"][:, i], label="measured", lw=1)
        ax.plot(t, rec["q_target"][:, i], label="target", lw=1, ls="--")
        ax.set_title(joints[i], fontsize=9)
        ax.set_ylabel("rad", fontsize=8)
    axes[0, 0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle("Joint tracking — " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "joints.png"), dpi=90)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(12, 6), sharex=True)
    for k, name in enumerate(["vx (m/s)", "vy (m/s)", "wz (rad/s)"]):
        a1.plot(t, rec["velocity"][:, k], label=name)
    a1.legend()
    a1.set_ylabel("command")
    a2.step(t, rec["mode"], where="post")
    a2.set_yticks(range(len(modes)))
    a2.set_yticklabels(modes)
    a2.set_xlabel("time (s)")
    fig.suptitle("Command and mode — " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "command.png"), dpi=90)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4))
    a1.hist(rec["compute_us"], bins=60)
    a1.set_xlabel("cycle compute time (us)")
    a1.set_title(f"median {np.median(rec['compute_us']):.0f} us, p99 {np.percentile(rec['compute_us'], 99):.0f} us")
    period = rec["period_us"][1:]
    a2.hist(period, bins=60)
    a2.set_xlabel("cycle period (us)")
    if len(period):
        a2.set_title(f"median {np.median(period):.0f} us, p99 {np.percentile(period, 99):.0f} us")
    fig.suptitle("Timing — " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "timing.png"), dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(12, 4))
    for bit, name in enumerate(safety_flags):
        hits = (rec["safety_flags"] >> bit) & 1
        ax.scatter(t[hits == 1], np.full(int(hits.sum()), bit), s=4)
    ax.set_yticks(range(len(safety_flags)))
    ax.set_yticklabels(safety_flags, fontsize=8)
    ax.set_xlabel("time (s)")
    ax.set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + 1)
    fig.suptitle("Safety interventions — " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "safety.png"), dpi=90)
    plt.close(fig)

    written = "joints,command,timing,safety"
    names = rec.dtype.names
    if "depth_age_s" in names and np.isfinite(rec["depth_age_s"]).any():
        depth = np.isfinite(rec["depth_age_s"])
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(12, 6), sharex=True)
        a1.plot(t[depth], rec["depth_age_s"][depth] * 1e3, lw=1)
        a1.set_ylabel("depth age (ms)")
        a2.plot(t[depth], rec["depth_valid_fraction"][depth], lw=1, label="valid pixel fraction")
        a2.plot(t[depth], rec["depth_compute_ms"][depth] / max(1e-9, rec["depth_compute_ms"].max()), lw=1,
                label=f"depth compute / {rec['depth_compute_ms'].max():.1f} ms")
        a2.legend(fontsize=8)
        a2.set_xlabel("time (s)")
        fig.suptitle("Depth — " + title)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "depth.png"), dpi=90)
        plt.close(fig)
        written += ",depth"
    print(f"plot_log: {len(rec)} cycles over {t[-1]:.1f} s -> {out}/{{{written}}}.png")


if __name__ == "__main__":
    main()
