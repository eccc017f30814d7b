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

import os
import sys
import warnings

# One BLAS thread: on this shared 2-core machine a second one slows torch down (docs/training.md);
# set before numpy and torch load OpenBLAS.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, TOOLS)

from train import cli, config as config_module  # noqa: E402


def _load_config(path):
    return config_module.load(path) if path else None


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
        cli.write_eval("teacher", results, text, out)


def main():
    warnings.filterwarnings("ignore")  # torch.onnx's export chatter
    parser, sub = cli.parser(__doc__)
    cli.add_train(sub, "train a teacher", "training config YAML (tools/train/configs/)", cmd_train)
    cli.add_export(sub, "teacher", "go2_pipe_teacher", cmd_export)

    ev = cli.add_eval(sub, "RUN_DIR|BUNDLE_DIR", "results JSON (default RUN_DIR/eval.json for a run); a .md table "
                      "beside it", cmd_eval)
    ev.add_argument("--config", help="config whose physics and eval rows to use (default: the run's)")

    args = parser.parse_args()
    try:
        args.func(args)
    except config_module.ConfigError as e:  # loading a config, or building a run or its eval from it
        raise SystemExit(f"teacher: {e}")


if __name__ == "__main__":
    main()
