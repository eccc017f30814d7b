#!/usr/bin/python3
"""Plots of a burrow-eval run (docs/eval.md): reads DIR/results.json and the trials' trajectory
files, writes DIR/success_time.png, trajectories.png, centerline.png and speed.png.

Usage: /usr/bin/python3 tools/plot_eval.py DIR
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUTCOME_COLOURS = {"success": "tab:green", "fell": "tab:red", "stuck": "tab:orange",
                   "timeout": "tab:purple", "error": "tab:gray"}


def load(run_dir):
    with open(os.path.join(run_dir, "results.json")) as f:
        results = json.load(f)
    for trial in results["trials"]:
        points = []
        path = os.path.join(run_dir, trial.get("trajectory", ""))
        if trial.get("trajectory") and os.path.exists(path):
            with open(path) as f:
                points = [json.loads(line) for line in f if line.strip()]
        trial["points"] = points
    return results


def row_label(row):
    if row["world"] == "pipe":
        label = "r %.3f m" % row["radius_m"]
        return label + (" + %d obst." % row["obstacle_count"] if row["obstacles"] else "")
    return row["name"]


def plot_success_time(results, out):
    rows = sorted(results["rows"], key=lambda r: (r["world"] != "pipe", r.get("radius_m") or 0, r["obstacles"]))
    labels = [row_label(r) for r in rows]
    xs = range(len(rows))
    fig, ax = plt.subplots(figsize=(max(5, 1.4 * len(rows)), 4))
    ax.bar(xs, [100 * r["success_rate"] for r in rows], color="tab:blue", alpha=0.6, label="success (this run)")
    paper_x = [i for i, r in enumerate(rows) if r.get("paper") and not r["paper"]["real_robot"]]
    ax.scatter(paper_x, [100 * rows[i]["paper"]["success_rate"] for i in paper_x], marker="_", s=400,
               color="black", label="success (paper)")
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 105)
    ax.set_xticks(list(xs))
    ax.set_xticklabels(labels, rotation=20, ha="right")
    times = ax.twinx()
    tx = [i for i, r in enumerate(rows) if r["mean_time_s"] is not None]
    times.plot(tx, [rows[i]["mean_time_s"] for i in tx], "o", color="tab:red", label="time (this run)")
    times.plot(paper_x, [rows[i]["paper"]["time_s"] for i in paper_x], "x", color="black", label="time (paper)")
    times.set_ylabel("mean crossing time of successes (s)")
    handles = ax.get_legend_handles_labels()[0] + times.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="lower left", fontsize=8)
    ax.set_title("%s: success and crossing time per setting" % results["suite"])
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def per_row_axes(results, title, ylabel):
    rows = results["rows"]
    fig, axes = plt.subplots(len(rows), 1, figsize=(9, 2.6 * len(rows)), squeeze=False)
    fig.suptitle(title)
    for ax, row in zip(axes[:, 0], rows):
        ax.set_title(row["name"] + " (" + row_label(row) + ")", fontsize=9)
        ax.set_ylabel(ylabel)
    axes[-1, 0].set_xlabel("progress along x (m)")
    return fig, {row["name"]: ax for row, ax in zip(rows, axes[:, 0])}


def trials_of(results, row):
    return [t for t in results["trials"] if t["row"] == row["name"] and t["points"]]


def plot_trajectories(results, out):
    fig, axes = per_row_axes(results, "Top view of the base (pipe outline in black)", "y (m)")
    for row in results["rows"]:
        ax = axes[row["name"]]
        if row["world"] == "pipe":
            r, length = row["radius_m"], row["length_m"]
            ax.plot([0, length, length, 0, 0], [r, r, -r, -r, r], color="black", linewidth=1)
        else:
            ax.axvline(row["length_m"], color="black", linewidth=1)
        for trial in trials_of(results, row):
            ax.plot([p["progress_x"] for p in trial["points"]], [p["y"] for p in trial["points"]],
                    color=OUTCOME_COLOURS.get(trial["outcome"], "tab:gray"), linewidth=1,
                    label="seed %d: %s" % (trial["seed"], trial["outcome"]))
        ax.set_aspect("equal", adjustable="datalim")
        if trials_of(results, row):
            ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_series(results, out, title, ylabel, value):
    fig, axes = per_row_axes(results, title, ylabel)
    for row in results["rows"]:
        ax = axes[row["name"]]
        for trial in trials_of(results, row):
            ax.plot([p["progress_x"] for p in trial["points"]], [value(p) for p in trial["points"]],
                    color=OUTCOME_COLOURS.get(trial["outcome"], "tab:gray"), linewidth=1,
                    label="seed %d: %s" % (trial["seed"], trial["outcome"]))
        if row["world"] == "pipe":
            ax.axvspan(0, row["length_m"], color="0.9", zorder=0)
        if trials_of(results, row):
            ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    run_dir = sys.argv[1]
    results = load(run_dir)
    plot_success_time(results, os.path.join(run_dir, "success_time.png"))
    plot_trajectories(results, os.path.join(run_dir, "trajectories.png"))
    plot_series(results, os.path.join(run_dir, "centerline.png"),
                "Distance of the base from the centre line (grey: inside the pipe)", "|y| (m)",
                lambda p: abs(p["y"]))
    plot_series(results, os.path.join(run_dir, "speed.png"), "Horizontal speed of the base", "speed (m/s)",
                lambda p: math.hypot(p["vx"], p["vy"]))
    print("plots in " + run_dir)


if __name__ == "__main__":
    main()
