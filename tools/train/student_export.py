"""A run's student as a policy bundle (pipe_student.write_bundle: encoder, head, actor ONNX and a
policy.yaml with the robot's 424 x 240 depth spec and no privileged input), README.md and the run's
config.yaml.

Verified before it is kept: each of the three graphs through burrow's engine (burrow-infer run)
must match torch within 1e-4 x max(1, |torch|) on inputs the run saw (its buffer's images, proprioception and
recurrent states) and on random ones, and the bundle must load through burrow's bundle loader
(burrow_sim_py.DepthPreprocessor loads it with LoadPolicyBundle).
"""

import os
import shutil
import tempfile

import numpy as np
import torch

import pipe_student
from export_policy import run_engine
from pipe_student import DEPTH_OUT, HIDDEN, HISTORY, IMAGE, LATENT, PROPRIO

from . import config as config_module
from . import dagger
from .env import import_batch_env

TOLERANCE = 1e-4


def graph_cases(student, buffer_data, count=6, seed=0):
    """[(graph file, input names, output names, torch function, cases)] for the three ONNX graphs."""
    rng = np.random.default_rng(seed)
    size = len(buffer_data["hidden0"])
    rows = rng.integers(0, size, count) if size else np.zeros(0, np.int64)
    f32 = np.float32
    images = [buffer_data["images"][r, 0][None, None].astype(f32) for r in rows]
    images += [rng.uniform(-0.5, 0.5, (1, 1) + IMAGE).astype(f32) for _ in range(2)]
    head = [[buffer_data["latent0"][r][None], buffer_data["proprio"][r, 0][None], buffer_data["hidden0"][r][None, None]]
            for r in rows]
    head += [[rng.normal(size=(1, LATENT)).astype(f32), rng.normal(size=(1, PROPRIO)).astype(f32),
              rng.normal(scale=0.5, size=(1, 1, HIDDEN)).astype(f32)] for _ in range(2)]
    actor = [[buffer_data["history"][r, 0][None], buffer_data["depth_out0"][r][None]] for r in rows]
    actor += [[rng.normal(size=(1, HISTORY, PROPRIO)).astype(f32),
               np.tanh(rng.normal(size=(1, DEPTH_OUT))).astype(f32)] for _ in range(2)]
    return [
        ("encoder.onnx", ["depth"], ["latent"], lambda x: (student.encoder(x),), [[i] for i in images]),
        ("head.onnx", ["latent", "proprio", "h_in"], ["depth_out", "h_out"], student.head, head),
        ("actor.onnx", ["history", "depth_out"], ["actions"], lambda *x: (student.actor(*x),), actor),
    ]


def verify(student, bundle_dir, infer, buffer_data):
    """Largest |engine - torch| / max(1, |torch|) over the graphs; SystemExit past TOLERANCE."""
    worst = 0.0
    for model, inputs, outputs, function, cases in graph_cases(student, buffer_data):
        got = run_engine(infer, os.path.join(bundle_dir, model), inputs, outputs, cases)
        for case, engine in zip(cases, got):
            with torch.no_grad():
                expected = [t.numpy().ravel() for t in function(*[torch.from_numpy(x) for x in case])]
            for name, e, g in zip(outputs, expected, engine):
                # Relative to the torch value past 1: the encoder's unbounded latent sums 62400 products.
                diff = float(np.max(np.abs(e - g) / np.maximum(1.0, np.abs(e)))) if e.shape == g.shape else float("inf")
                if diff > TOLERANCE:
                    raise SystemExit(f"student export: {model} output {name}: burrow's engine differs from torch by "
                                     f"{diff:.3g} (> {TOLERANCE:g} x max(1, |torch|)); not written")
                worst = max(worst, diff)
    return worst


def export(run_dir, out_dir, infer, name="go2_pipe_student", sim_module=None):
    if not os.access(infer, os.X_OK):
        raise SystemExit(f"student export: {infer} is not executable; build burrow-infer first")
    student, state = dagger.load_student(run_dir)
    cfg = state["config"]
    description = (f"Depth student distilled by tools/train/student.py (DAgger, {state['iteration']} iterations, "
                   f"{state['env_steps']} environment steps) from the teacher {cfg['teacher']}. Depth and "
                   "proprioception only: runs on the robot.")
    with tempfile.TemporaryDirectory() as tmp:
        candidate = os.path.join(tmp, "bundle")
        pipe_student.write_bundle(student, candidate, name, description)
        worst = verify(student, candidate, infer, state["state"]["buffer"]["data"])
        sim = import_batch_env(sim_module)
        loaded = sim.DepthPreprocessor(candidate, config_module.repo_path(dagger.ROBOT))  # burrow's loader
        with open(os.path.join(candidate, "policy.yaml")) as f:
            if "privileged" in f.read():
                raise SystemExit("student export: the bundle declares privileged input")
        os.makedirs(out_dir, exist_ok=True)
        for item in os.listdir(candidate):
            shutil.copyfile(os.path.join(candidate, item), os.path.join(out_dir, item))
    shutil.copyfile(os.path.join(run_dir, "config.yaml"), os.path.join(out_dir, "config.yaml"))
    camera = cfg["env"]["camera"]
    width, height = loaded.camera_size
    scores = "Not evaluated: run `tools/train/student.py eval` on the run before exporting, and burrow-eval."
    if os.path.exists(os.path.join(run_dir, "eval.md")):
        with open(os.path.join(run_dir, "eval.md")) as f:
            scores = f.read().strip()
    with open(os.path.join(out_dir, "README.md"), "w") as f:
        f.write(f"""# {name} — pipe depth student

| | |
| --- | --- |
| what | tools/pipe_student.py's student: depth encoder (58 x 87, 10 Hz), GRU head (10 Hz), history actor (50 Hz) |
| trained with | `tools/train/student.py train`, DAgger from the teacher `{cfg['teacher']}` (docs/training.md) |
| iterations | {state['iteration']} ({state['env_steps']} environment steps, {cfg['env']['num_worlds']} worlds) |
| wall time | {state['wall_s'] / 3600.0:.2f} h |
| training camera | {camera['width']} x {camera['height']} (this bundle: {width} x {height}, the robot's D435) |
| export check | burrow-infer vs torch, every graph: max difference {worst:.3g} (tolerance {TOLERANCE:g} x max(1, abs torch)) |

The full configuration is `config.yaml` in this folder.

## Scores (`student.py eval`, batch environment, training camera)

{scores}
""")
    return out_dir, worst
