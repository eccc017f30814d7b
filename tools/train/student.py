#!/usr/bin/python3
"""Distil a pipe teacher into burrow's depth student (the seed paper's stage two) with DAgger in
burrow-sim's batch environment, export it as a policy bundle, evaluate it. docs/training.md,
"Student", has the method and every setting.

  student.py train --teacher RUN_DIR|TEACHER_BUNDLE --config tools/train/configs/student.yaml --out RUN_DIR
  student.py train --out RUN_DIR --resume
  student.py export RUN_DIR --out config/policies/go2_pipe_student
  student.py eval RUN_DIR [--trials N] [--camera-noise K] [--frame-drop P] [--out results.json]

Needs what teacher.py needs (Debian's python3 with torch, the burrow_sim_py module from --sim-module,
$BURROW_SIM_PY or build/python) and burrow-infer for export (--infer, default build/bin/burrow-infer).
"""

import os
import sys
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as teacher.py: one BLAS thread on 2 shared cores

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, TOOLS)

from train import cli, config as config_module  # noqa: E402


def cmd_train(args):
    from train import dagger
    if not args.config and not args.resume:
        raise SystemExit("student train: --config is required (unless --resume)")
    cfg = None
    if args.config:
        try:
            cfg = dagger.load_config(args.config)
        except config_module.ConfigError as e:
            raise SystemExit(f"student: {e}")
        if args.teacher:
            cfg["teacher"] = os.path.abspath(args.teacher)
    path = dagger.train(cfg, args.out, resume=args.resume, sim_module=args.sim_module, stop_at=args.stop_at,
                        quiet=args.quiet)
    print(f"student: checkpoint {path}", file=sys.stderr)


def cmd_export(args):
    from train import student_export
    out, worst = student_export.export(args.run_dir, args.out, args.infer, name=args.name, sim_module=args.sim_module)
    print(f"student: wrote bundle {out} (burrow-infer vs torch max |diff| {worst:.3g})", file=sys.stderr)


def cmd_eval(args):
    from train import dagger, evaluate
    if os.path.exists(os.path.join(args.source, "policy.yaml")):
        raise SystemExit("student eval: evaluating a bundle is not supported yet; give the run directory "
                         "(burrow-eval runs bundles with the controller in the loop)")
    results, cfg = dagger.evaluate_run(args.source, sim_module=args.sim_module, trials=args.trials, quiet=args.quiet,
                                       camera_noise=args.camera_noise, frame_drop=args.frame_drop)
    text = evaluate.table(results, cfg["eval"]["target_speed"])
    print(text)
    out = args.out or os.path.join(args.source, "eval.json")
    cli.write_eval("student", results, text, out)


def main():
    warnings.filterwarnings("ignore")  # torch.onnx's export chatter
    parser, sub = cli.parser(__doc__)
    train = cli.add_train(sub, "distil a student", "distillation config YAML (tools/train/configs/student*.yaml)",
                          cmd_train)
    train.add_argument("--teacher", metavar="RUN_DIR|BUNDLE_DIR", help="the teacher: a teacher.py run or its bundle")
    cli.add_export(sub, "student", "go2_pipe_student", cmd_export)

    ev = cli.add_eval(sub, "RUN_DIR", "results JSON (default RUN_DIR/eval.json); a .md table beside it", cmd_eval)
    ev.add_argument("--camera-noise", type=float, metavar="K",
                    help="depth noise stddev K x Z^2 (default the scenario's), e.g. twice the training range's top")
    ev.add_argument("--frame-drop", type=float, default=0.0, metavar="P", help="fraction of frames dropped")

    args = parser.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
