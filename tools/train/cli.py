"""The command line teacher.py and student.py share: the parser with its train and export commands,
and writing an evaluation's results."""

import argparse
import os
import sys

from . import config as config_module


def parser(description):
    """(parser, subparsers) with the common --sim-module option."""
    top = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    top.add_argument("--sim-module", help="directory of burrow_sim_py (default $BURROW_SIM_PY or build/python)")
    return top, top.add_subparsers(dest="command", required=True)


def add_train(sub, what, config_help, func):
    """The `train` command: --config, --out, --resume, --stop-at, --quiet."""
    train = sub.add_parser("train", help=f"{what} (or resume) into RUN_DIR")
    train.add_argument("--config", help=config_help)
    train.add_argument("--out", required=True, metavar="RUN_DIR", help="run directory: log, checkpoints, plots")
    train.add_argument("--resume", action="store_true", help="continue from RUN_DIR's last checkpoint")
    train.add_argument("--stop-at", type=int, metavar="ITERATION",
                       help="checkpoint and stop after this iteration (an interruption on purpose)")
    train.add_argument("--quiet", action="store_true", help="no progress bar")
    train.set_defaults(func=func)
    return train


def add_export(sub, what, default_name, func):
    """The `export` command: RUN_DIR --out BUNDLE_DIR [--name] [--infer]."""
    export = sub.add_parser("export", help=f"write RUN_DIR's {what} as a policy bundle")
    export.add_argument("run_dir", metavar="RUN_DIR")
    export.add_argument("--out", required=True, metavar="BUNDLE_DIR")
    export.add_argument("--name", default=default_name)
    export.add_argument("--infer", default=os.path.join(config_module.REPO, "build", "bin", "burrow-infer"),
                        help="burrow-infer, which verifies the ONNX (default build/bin/burrow-infer)")
    export.set_defaults(func=func)
    return export


def add_eval(sub, source, out_help, func):
    """The `eval` command: SOURCE [--trials] [--out] [--quiet]."""
    ev = sub.add_parser("eval", help="success and crossing time per pipe radius in the batch environment")
    ev.add_argument("source", metavar=source)
    ev.add_argument("--trials", type=int, help="episodes per row (default eval.trials)")
    ev.add_argument("--out", help=out_help)
    ev.add_argument("--quiet", action="store_true")
    ev.set_defaults(func=func)
    return ev


def write_eval(tool, results, text, out):
    """results as JSON at `out`, the table as Markdown beside it."""
    from . import evaluate  # torch: not for --help
    evaluate.write(results, out)
    with open(os.path.splitext(out)[0] + ".md", "w") as f:
        f.write(text + "\n")
    print(f"{tool}: wrote {out}", file=sys.stderr)
