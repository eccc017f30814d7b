"""Pipe-crossing evaluation in the batch environment: for every (radius, obstacle count) row, `trials`
episodes from the platform through the whole pipe at a fixed target speed, with the policy's mean
action after eval.settle_s in burrow-controller's Stand stance (env.settle; stood up as the controller
stands the robot up, eval.stand_up), the command ramped up as
the controller's shaper does (eval.command_accel), no randomisation and no pushes, wall friction as
configured (0.2: the seed's Table III).
Success = the base passed the pipe's exit before the time limit; crossing time = episode time at
that instant. This is the training-side check; the acceptance numbers come from burrow-eval with
the real controller in the loop (docs/eval.md).
"""

import copy
import json
import os

import numpy as np
import torch

from . import bundle as bundle_module
from . import checkpoint
from . import config as config_module
from .env import DONE_FELL, DONE_PASSED_EXIT, TeacherEnv, import_batch_env
from .model import ActorGraph, OnnxPolicy, Teacher
from .trainer import configure_torch

# The seed paper's stage-three numbers that issue 11 quotes (18 m, wall friction 0.2).
SEED_REFERENCE = {(0.2, 0): "100 % in 22.74 s", (0.2, 4): "93.75 % in 25.32 s"}


def load_policy(source):
    """(policy module, bundle dict, observation spec, config or None) from a run dir or a bundle dir."""
    if os.path.exists(os.path.join(source, "policy.yaml")):
        bundle = bundle_module.load_bundle(source)
        stage = bundle["stages"][0]
        if len(bundle["stages"]) != 1 or len(bundle["observations"]) != 1:
            raise SystemExit(f"teacher eval: {source}: only single-stage, single-observation bundles are supported")
        return OnnxPolicy(os.path.join(source, stage["model"])).eval(), bundle, bundle["observations"][0], None
    path = checkpoint.latest(source)
    if path is None:
        raise SystemExit(f"teacher eval: {source} is neither a bundle (policy.yaml) nor a run (checkpoints/)")
    state = checkpoint.load(path)
    cfg = config_module.complete(state["config"], path)
    model = Teacher(bundle_module.PROPRIO, bundle_module.privileged_size(cfg), cfg["model"])
    model.load_state_dict(state["model"])
    return ActorGraph(model).eval(), bundle_module.load_bundle(cfg["warm_start"]), \
        bundle_module.observation_spec(cfg), cfg


def eval_config(cfg, rows, trials):
    """The training config turned into an evaluation one: no randomisation but the spawn's
    (eval.spawn_yaw, eval.spawn_jitter), no pushes, every trial at the fixed speed."""
    out = copy.deepcopy(cfg)
    ev = cfg["eval"]
    env = out["env"]
    env["num_worlds"] = len(rows) * trials
    env["randomisation"] = {"spawn_yaw": [-ev["spawn_yaw"], ev["spawn_yaw"]]} if ev["spawn_yaw"] > 0 else {}
    env["target_speed"] = [ev["target_speed"], ev["target_speed"]]
    env["stand_share"] = 0.0  # training's standing episodes: a trial commanded 0 m/s can only fail
    env["command_accel"] = ev["command_accel"]
    if not 0.0 <= ev["settle_s"] <= 10.0:
        raise config_module.ConfigError(f"eval.settle_s: expected 0-10 s, got {ev['settle_s']}")
    env["settle"] = dict(env["settle"], share=1.0 if ev["settle_s"] > 0 else 0.0, seconds=[ev["settle_s"]] * 2,
                         stand_up=dict(env["settle"]["stand_up"], enabled=bool(ev["stand_up"])))
    overrides = copy.deepcopy(env["scenario_overrides"])
    overrides["pushes"] = {"interval_s": 0.0}
    jitter = ev["spawn_jitter"]
    if len(jitter) != 2 or not all(isinstance(v, (int, float)) and v >= 0 for v in jitter):
        raise config_module.ConfigError(f"eval.spawn_jitter: expected [x, y] in m, both >= 0, got {jitter!r}")
    overrides.setdefault("robot", {})["spawn_jitter"] = {"x": float(jitter[0]), "y": float(jitter[1])}
    world = overrides.setdefault("world", {})
    world["friction_static"] = ev["wall_friction"]
    world["friction_dynamic"] = min(ev["wall_friction"], world.get("friction_dynamic", 0.1))
    env["scenario_overrides"] = overrides
    return out


def evaluate(source, cfg, sim_module=None, trials=None, quiet=False):
    """Runs the rows of cfg['eval'] for the teacher at `source`; returns the result rows."""
    policy, bundle, spec, run_cfg = load_policy(source)
    cfg = cfg or run_cfg
    if cfg is None:
        raise SystemExit("teacher eval: a bundle needs --config (its physics and evaluation rows)")
    configure_torch(cfg)

    def act(obs, env):
        with torch.no_grad():
            return policy(torch.from_numpy(obs)).numpy()
    return run_rows(act, cfg, bundle, spec, sim_module, trials, quiet)


def run_rows(act, cfg, bundle, spec, sim_module=None, trials=None, quiet=False, depth=False, label="teacher eval"):
    """The rows of cfg['eval'] for a policy `act(obs, env) -> raw actions [N, 12]` (obs: the observation
    `spec` of every world, env: the TeacherEnv, fresh from its reset at the first call); result rows."""
    ev = cfg["eval"]
    trials = trials or ev["trials"]
    rows = [(float(r), int(o)) for r in ev["radii"] for o in ev["obstacles"]]
    ecfg = eval_config(cfg, rows, trials)
    rng = np.random.default_rng(cfg["seed"] + 1_000_003)
    env = TeacherEnv(ecfg, bundle, spec, rng, import_batch_env(sim_module), episode_length_s=ev["episode_length_s"],
                     curriculum=False, depth=depth)
    radius = np.repeat([r for r, _ in rows], trials)
    obstacles = np.repeat([o for _, o in rows], trials)
    obs = env.reset_all(radius=radius, obstacles=obstacles)
    n = env.num_worlds
    reason = np.zeros(n, np.int64)
    steps = np.zeros(n, np.int64)
    walked = np.zeros(n)
    for step in range(env.max_steps):
        obs, _, _, ended, _, _ = env.step(act(obs, env), auto_reset=False)
        first = ended & (reason == 0)
        reason[first] = env.env.done_reason[first]
        steps[first] = step + 1
        walked[first] = env.env.progress[first] - env.start_progress[first]
        if (reason != 0).all():
            break
        if not quiet and step % 500 == 0:
            print(f"{label}: {step * env.env.control_period:.0f} s, {int((reason != 0).sum())}/{n} done",
                  flush=True)
    period = env.env.control_period
    results = []
    for k, (r, o) in enumerate(rows):
        sl = slice(k * trials, (k + 1) * trials)
        passed = reason[sl] == DONE_PASSED_EXIT
        times = steps[sl][passed] * period
        results.append({"radius": r, "obstacles": o, "trials": trials, "success": int(passed.sum()),
                        "success_rate": float(passed.mean()), "fell": int((reason[sl] == DONE_FELL).sum()),
                        "crossing_time_s": float(times.mean()) if len(times) else None,
                        "mean_walked_m": float(walked[sl].mean()), "seed": SEED_REFERENCE.get((r, o))})
    return results


def table(results, speed):
    lines = ["| r (m) | obstacles | success | crossing time (s) | fell | mean walked (m) | seed (stage 3) |",
             "| ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    for row in results:
        t = f"{row['crossing_time_s']:.2f}" if row["crossing_time_s"] is not None else "-"
        lines.append(f"| {row['radius']:.2f} | {row['obstacles']} | {row['success']}/{row['trials']} "
                     f"({100 * row['success_rate']:.1f} %) | {t} | {row['fell']} | {row['mean_walked_m']:.2f} | "
                     f"{row['seed'] or ''} |")
    return f"target speed {speed} m/s\n" + "\n".join(lines)


def write(results, path):
    with open(path, "w") as f:
        json.dump(results, f, indent=1)
