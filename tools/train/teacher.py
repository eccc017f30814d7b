#!/usr/bin/python3
"""Train burrow's pipe teacher (the seed paper's stage one) in burrow-sim's batch environment, export
it as a policy bundle, evaluate it. docs/training.md has the method, every term and the numbers.

  teacher.py train --config tools/train/configs/teacher.yaml --out /work/runs/teacher-1 [--resume]
  teacher.py export RUN_DIR --out config/policies/go2_pipe_teacher
  teacher.py eval RUN_DIR|BUNDLE_DIR [--config CFG] [--trials N] [--out results.json]

Needs Debian's python3 with python3-torch, -numpy, -onnx, -yaml, -matplotlib, and the batch
environment's module (build target burrow_sim_py; found in --sim-module, $BURROW_SIM_PY or
build/python). Export also needs burrow-infer (--infer, default build/bin/burrow-infer).
"""

import argparse
import os
import sys
import warnings

# One BLAS thread: on this shared 2-core machine a second one slows torch down (docs/training.md);
# set before numpy and torch load OpenBLAS.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, TOOLS)

from train import config as config_module  # noqa: E402


def _load_config(path):
    try:
        return config_module.load(path) if path else None
    except config_module.ConfigError as e:
        raise SystemExit(f"teacher: {e}")


def cmd_train(args):
    from train import trainer
    if not args.config and not args.resume:
        raise SystemExit("teacher train: --config is required (unless --resume)")
    path = trainer.train(_load_config(args.config), args.out, resume=args.resume, sim_module=args.sim_module,
                         stop_at=args.stop_at, quiet=args.quiet)
    print(f"teacher: checkpoint {path}", file=sys.stderr)


def cmd_export(args):
    from train import export
    out, worst = export.export(args.run_dir, args.out, args.infer, name=args.name)
    print(f"teacher: wrote bundle {out} (burrow-infer vs torch max |diff| {worst:.3g})", file=sys.stderr)


def cmd_eval(args):
    from train import evaluate
    cfg = _load_config(args.config)
    results = evaluate.evaluate(args.source, cfg, sim_module=args.sim_module, trials=args.trials, quiet=args.quiet)
    speed = (cfg or evaluate.load_policy(args.source)[3])["eval"]["target_speed"]
    text = evaluate.table(results, speed)
    print(text)
    out = args.out or (os.path.join(args.source, "eval.json") if not os.path.exists(
        os.path.join(args.source, "policy.yaml")) else None)
    if out:
        evaluate.write(results, out)
        with open(os.path.splitext(out)[0] + ".md", "w") as f:
            f.write(text + "\n")
        print(f"teacher: wrote {out}", file=sys.stderr)


def main():
    warnings.filterwarnings("ignore")  # torch.onnx's export chatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sim-module", help="directory of burrow_sim_py (default $BURROW_SIM_PY or build/python)")
    sub = parser.add_subparsers(dest="command", required=True)

    train = sub.add_parser("train", help="train (or resume) a teacher into RUN_DIR")
    train.add_argument("--config", help="training config YAML (tools/train/configs/)")
    train.add_argument("--out", required=True, metavar="RUN_DIR", help="run directory: log, checkpoints, plots")
    train.add_argument("--resume", action="store_true", help="continue from RUN_DIR's last checkpoint")
    train.add_argument("--stop-at", type=int, metavar="ITERATION",
                       help="checkpoint and stop after this iteration (an interruption on purpose)")
    train.add_argument("--quiet", action="store_true", help="no progress bar")
    train.set_defaults(func=cmd_train)

    export = sub.add_parser("export", help="write RUN_DIR's teacher as a policy bundle")
    export.add_argument("run_dir", metavar="RUN_DIR")
    export.add_argument("--out", required=True, metavar="BUNDLE_DIR")
    export.add_argument("--name", default="go2_pipe_teacher")
    export.add_argument("--infer", default=os.path.join(config_module.REPO, "build", "bin", "burrow-infer"),
                        help="burrow-infer, which verifies the ONNX (default build/bin/burrow-infer)")
    export.set_defaults(func=cmd_export)

    ev = sub.add_parser("eval", help="success and crossing time per pipe radius in the batch environment")
    ev.add_argument("source", metavar="RUN_DIR|BUNDLE_DIR")
    ev.add_argument("--config", help="config whose physics and eval rows to use (default: the run's)")
    ev.add_argument("--trials", type=int, help="episodes per row (default eval.trials)")
    ev.add_argument("--out", help="results JSON (default RUN_DIR/eval.json for a run); a .md table beside it")
    ev.add_argument("--quiet", action="store_true")
    ev.set_defaults(func=cmd_eval)

    args = parser.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
