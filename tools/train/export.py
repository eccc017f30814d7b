"""A run's teacher as a policy bundle: policy.onnx (one observation vector in: the 49 proprioception
values then the privileged vector, in the order policy.yaml declares; 12 actions out), policy.yaml,
README.md (how it was trained, on what, for how long, and its scores if the run was evaluated)
and the warm-start bundle's licence file(s), since the weights started from it.

The ONNX is verified before it is written: burrow's engine (burrow-infer run) must match torch
within 1e-5 + 1e-5 x |torch| on the run's own last observations and on random ones.
"""

import glob
import os
import platform
import shutil
import tempfile

import numpy as np
import torch

from export_policy import run_engine

from . import bundle as bundle_module
from . import checkpoint
from . import training_log
from .model import ActorGraph, Teacher

TOLERANCE = 1e-5
OPSET = 17


def _cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _verify(graph, onnx_path, observations, infer):
    cases = [[obs[None].astype(np.float32)] for obs in observations]
    with torch.no_grad():
        expected = [graph(torch.from_numpy(case[0])).numpy().ravel() for case in cases]
    got = run_engine(infer, onnx_path, ["obs"], ["actions"], cases)
    worst = 0.0
    for e, (g,) in zip(expected, got):
        if e.shape != g.shape or np.any(np.abs(e - g) > TOLERANCE + TOLERANCE * np.abs(e)):
            raise SystemExit(f"teacher export: burrow's engine disagrees with torch (max |diff| "
                             f"{float(np.max(np.abs(e - g))):.3g}); not written")
        worst = max(worst, float(np.max(np.abs(e - g))))
    return worst, len(cases)


def _warm_start(cfg, base):
    """The README's "warm start" row: where the run's networks came from (`base`: its warm_start bundle)."""
    model = cfg["model"]
    if model["initial_weights"]:
        return (f"every network and the action std from `{model['initial_weights']}` (model.initial_weights); "
                f"action mapping and gains from `{cfg['warm_start']}`")
    if not model["warm_start"]:
        start = "none (actor from scratch)"
    elif any(t["type"] == "privileged" for t in base["observations"][0]["terms"]):
        start = f"encoder and actor from the teacher `{cfg['warm_start']}` ({base.get('description', '').strip()})"
    else:
        start = f"actor from `{cfg['warm_start']}` (first layer widened with zero columns)"
    return f"{start}, fresh critic, initial action std {model['init_std']}"


def _readme(cfg, base, state, records, name, worst, cases, eval_table):
    env, model, curriculum = cfg["env"], cfg["model"], cfg["curriculum"]
    recent = records[-50:]
    by_radius = {}
    for rec in recent:
        for key, counts in rec["episodes_by_radius"].items():
            entry = by_radius.setdefault(key, [0, 0, 0])
            for k in range(3):
                entry[k] += counts[k]
    episode_rows = "\n".join(f"| {k} | {v[0]} | {v[1] / max(1, v[0]):.2f} | {v[2] / max(1, v[0]):.2f} |"
                             for k, v in sorted(by_radius.items()))
    scans = f"2 x {len(env['scan_x'])} x {len(env['scan_y'])}"
    facts = [
        ("what", f"the seed paper's stage-one teacher: proprioception ({bundle_module.PROPRIO}) + privileged vector "
                 f"({bundle_module.privileged_size(cfg)}: bidirectional height scans {scans}, base velocity, friction, "
                 f"added mass, motor strength) -> privileged encoder (latent {model['latent']}) -> actor MLP "
                 f"{'-'.join(map(str, model['actor_hidden']))} ELU -> 12 actions"),
        ("runs", "**in simulation only**: the privileged terms come from burrow-sim; a real robot has none"),
        ("trained with", "`tools/train/teacher.py train` (PPO, docs/training.md) in burrow-sim's batch environment"),
        ("warm start", _warm_start(cfg, base)),
        ("iterations", f"{state['iteration']} ({state['env_steps']} environment steps, {env['num_worlds']} worlds x "
                       f"{cfg['ppo']['steps_per_iteration']} steps per iteration)"),
        ("wall time", f"{state['wall_s'] / 3600.0:.2f} h on {_cpu_model()} ({os.cpu_count()} cores), "
                      f"torch {torch.__version__} on CPU"),
        ("seed", str(cfg["seed"])),
        ("rewards", ", ".join(f"{k} {v:g}" for k, v in cfg["rewards"]["weights"].items())
         + f"; x control period: {cfg['rewards']['scale_by_dt']}"),
        ("curriculum at the end", f"worlds per level {records[-1]['level_histogram'] if records else '-'} (radius "
                                  f"{curriculum['radius'][0]} -> {curriculum['radius'][1]} m, obstacles "
                                  f"{curriculum['obstacles'][0]} -> {curriculum['obstacles'][1]})"),
        ("export check", f"burrow-infer vs torch on {cases} observations: max abs difference {worst:.3g} "
                         f"(tolerance {TOLERANCE:g} + {TOLERANCE:g} x abs)"),
        ("licence", f"the weights started from `{cfg['warm_start']}`; its licence file(s) are copied here"),
    ]
    table = "\n".join(f"| {k} | {v} |" for k, v in facts)
    not_evaluated = "Not evaluated: run `tools/train/teacher.py eval` on the run before exporting, and burrow-eval."
    return f"""# {name} — pipe teacher (simulation only)

| | |
| --- | --- |
{table}

The full configuration is `config.yaml` in this folder.

## Training episodes (last {len(recent)} iterations)

| radius (m) | episodes | success (walked > {curriculum['up']} x v x T) | fell |
| --- | ---: | ---: | ---: |
{episode_rows}

## Scores (`teacher.py eval`, batch environment)

{eval_table or not_evaluated}
"""


def export(run_dir, out_dir, infer, name="go2_pipe_teacher", description=None):
    path = checkpoint.latest(run_dir)
    if path is None:
        raise SystemExit(f"teacher export: no checkpoint in {run_dir}")
    if not os.access(infer, os.X_OK):
        raise SystemExit(f"teacher export: {infer} is not executable; build burrow-infer first")
    state = checkpoint.load(path)
    cfg = state["config"]
    model = Teacher(bundle_module.PROPRIO, bundle_module.privileged_size(cfg), cfg["model"])
    model.load_state_dict(state["model"])
    graph = ActorGraph(model).eval()
    size = bundle_module.PROPRIO + bundle_module.privileged_size(cfg)
    base = bundle_module.load_bundle(cfg["warm_start"])
    rng = np.random.default_rng(0)
    run_obs = np.asarray(state["env"]["obs"], np.float32)
    observations = list(run_obs[:8]) + list(rng.uniform(-1.0, 1.0, size=(4, size)).astype(np.float32))
    os.makedirs(out_dir, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        candidate = os.path.join(tmp, "policy.onnx")
        with torch.no_grad():
            torch.onnx.export(graph, (torch.zeros(1, size),), candidate, opset_version=OPSET, input_names=["obs"],
                              output_names=["actions"], do_constant_folding=True)
        worst, cases = _verify(graph, candidate, observations, infer)
        shutil.copyfile(candidate, os.path.join(out_dir, "policy.onnx"))
    start = (f"every network from {cfg['model']['initial_weights']}" if cfg["model"]["initial_weights"]
             else f"warm-started from {os.path.basename(cfg['warm_start'])}")
    description = description or (
        f"Pipe teacher trained by tools/train/teacher.py ({state['iteration']} PPO iterations, {start}). "
        f"Privileged inputs: simulation only.")
    bundle_module.write_policy_yaml(os.path.join(out_dir, "policy.yaml"), cfg, base, name, description, "policy.onnx")
    with open(os.path.join(out_dir, "config.yaml"), "w") as f, open(os.path.join(run_dir, "config.yaml")) as src:
        f.write(src.read())
    eval_md = os.path.join(run_dir, "eval.md")
    eval_table = None
    if os.path.exists(eval_md):
        with open(eval_md) as f:
            eval_table = f.read()
    with open(os.path.join(out_dir, "README.md"), "w") as f:
        f.write(_readme(cfg, base, state, training_log.read(run_dir), name, worst, cases, eval_table))
    for licence in glob.glob(os.path.join(base["dir"], "LICENSE*")):
        shutil.copyfile(licence, os.path.join(out_dir, os.path.basename(licence)))
    return out_dir, worst
