#!/usr/bin/python3
"""Training speed of the pipe teacher (tools/train) on this machine; prints numbers, asserts nothing.

  bench/train_bench.py torch [--config CFG]            PPO update and rollout inference at the config's sizes
  bench/train_bench.py torch --compare-blas            the same under the reference BLAS and under OpenBLAS
  bench/train_bench.py env [--config CFG] [--steps N]  environment steps/s per physics choice, the
                                                       warm-started teacher walking (--sim-module DIR)

The BLAS comparison runs this script twice in child processes, once with LD_LIBRARY_PATH pointing
at Debian's reference BLAS (/usr/lib/<arch>/blas) and once at OpenBLAS (/usr/lib/<arch>/openblas-pthread),
so both are measured on one machine state without changing the system's alternatives. Threads as
tools/train runs them: the config's train.torch_threads, one OpenBLAS thread (OPENBLAS_NUM_THREADS).
docs/training.md records the results.
"""

import argparse
import copy
import os
import platform
import resource
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "tools"))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from train import bundle as bundle_module  # noqa: E402
from train import config as config_module  # noqa: E402
from train.model import Teacher  # noqa: E402
from train.ppo import PPO, Rollout, sample  # noqa: E402

DEFAULT_CONFIG = os.path.join(REPO, "tools", "train", "configs", "teacher.yaml")


def loaded_blas():
    with open("/proc/self/maps") as f:
        names = {line.split()[-1] for line in f if "blas" in line.lower()}
    return ", ".join(sorted(os.path.realpath(n) for n in names)) or "none"


def cpu_s():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def bench_torch(cfg, repeats):
    torch.set_num_threads(cfg["train"]["torch_threads"])
    n = cfg["env"]["num_worlds"]
    steps = cfg["ppo"]["steps_per_iteration"]
    size = bundle_module.PROPRIO + bundle_module.privileged_size(cfg)
    torch.manual_seed(0)
    model = Teacher(bundle_module.PROPRIO, bundle_module.privileged_size(cfg), cfg["model"])
    ppo = PPO(model, cfg["ppo"], cfg["ppo"]["learning_rate"])
    generator = torch.Generator().manual_seed(0)
    rollout = Rollout(steps, n, size)
    rollout.obs.normal_(generator=generator)
    obs = rollout.obs[0]
    t0 = time.monotonic()
    for t in range(steps):
        actions, log_probs, means, values, std = sample(model, rollout.obs[t], generator)
        rollout.actions[t], rollout.log_probs[t] = actions, log_probs
        rollout.means[t], rollout.values[t] = means, values
    infer_s = (time.monotonic() - t0) / steps
    rollout.std = std
    rollout.rewards.normal_(generator=generator)
    rollout.finish(model.value(obs).detach(), 0.99, 0.95)
    times = []
    for _ in range(repeats):
        t0 = time.monotonic()
        ppo.update(rollout, generator, train_actor=True)
        times.append(time.monotonic() - t0)
    print(f"blas: {loaded_blas()}")
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, batch {n} worlds x {steps} steps = "
          f"{n * steps} samples, {cfg['ppo']['epochs']} epochs x {cfg['ppo']['minibatches']} minibatches")
    print(f"rollout inference (sample + value, {n} worlds): {1e3 * infer_s:.2f} ms per step")
    print(f"ppo update: median {np.median(times):.3f} s, min {min(times):.3f} s over {repeats}")


def compare_blas(args):
    arch = {"x86_64": "x86_64-linux-gnu", "aarch64": "aarch64-linux-gnu"}.get(platform.machine(), "")
    for label, folders in (("reference BLAS", ("blas", "lapack")), ("OpenBLAS (pthread)", ("openblas-pthread",))):
        paths = [f"/usr/lib/{arch}/{folder}" for folder in folders]
        if not os.path.exists(os.path.join(paths[0], "libblas.so.3")):
            print(f"== {label}: {paths[0]}/libblas.so.3 not installed, skipped")
            continue
        print(f"== {label}", flush=True)
        env = dict(os.environ, LD_LIBRARY_PATH=":".join(paths))
        env.setdefault("OPENBLAS_NUM_THREADS", "1")  # as tools/train/teacher.py runs
        subprocess.run([sys.executable, os.path.abspath(__file__), "torch", "--config", args.config,
                        "--repeats", str(args.repeats)], env=env, check=True)


PHYSICS = {
    "staves, newton": {"physics": {"solver": "newton"}, "world": {"wall_collision": "staves"}},
    "staves, cg": {"physics": {"solver": "cg"}, "world": {"wall_collision": "staves"}},
    "duct, newton": {"physics": {"solver": "newton"}, "world": {"wall_collision": "duct"}},
    "duct, cg": {"physics": {"solver": "cg"}, "world": {"wall_collision": "duct"}},
}


def bench_env(cfg, steps, sim_module):
    from train.env import TeacherEnv, import_batch_env
    from train.model import warm_start
    sim = import_batch_env(sim_module)
    torch.set_num_threads(cfg["train"]["torch_threads"])
    base = bundle_module.load_bundle(cfg["warm_start"])
    spec = bundle_module.observation_spec(cfg)
    torch.manual_seed(0)
    model = Teacher(bundle_module.PROPRIO, bundle_module.privileged_size(cfg), cfg["model"])
    warm_start(model, os.path.join(base["dir"], base["stages"][0]["model"]))
    generator = torch.Generator().manual_seed(0)
    n = cfg["env"]["num_worlds"]
    print(f"{n} worlds, {cfg['env']['threads']} threads, timestep "
          f"{cfg['env']['scenario_overrides'].get('physics', {}).get('timestep', 'scenario')}, load average "
          f"{os.getloadavg()[0]:.1f}")
    print("| physics | env steps/s (wall, policy included) | CPU us per world step | "
          "env step only, wall us per world step |")
    print("| --- | ---: | ---: | ---: |")
    for name, override in PHYSICS.items():
        c = copy.deepcopy(cfg)
        overrides = c["env"]["scenario_overrides"]
        for key, value in override.items():
            overrides.setdefault(key, {}).update(value)
        env = TeacherEnv(c, base, spec, np.random.default_rng(0), sim)
        obs = env.reset_all()
        env_s = 0.0
        t0, c0 = time.monotonic(), cpu_s()
        for _ in range(steps):
            actions = sample(model, torch.from_numpy(obs), generator)[0].numpy()
            t1 = time.monotonic()
            obs = env.step(actions)[0]
            env_s += time.monotonic() - t1
        wall, cpu = time.monotonic() - t0, cpu_s() - c0
        print(f"| {name} | {steps * n / wall:.0f} | {1e6 * cpu / (steps * n):.0f} | {1e6 * env_s / (steps * n):.0f} |",
              flush=True)
        del env


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("mode", choices=["torch", "env"])
    parser.add_argument("--config", default=DEFAULT_CONFIG)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--compare-blas", action="store_true")
    parser.add_argument("--steps", type=int, default=250, help="env: control steps per physics choice")
    parser.add_argument("--sim-module", help="directory of burrow_sim_py")
    args = parser.parse_args()
    cfg = config_module.load(args.config)
    if args.mode == "torch":
        compare_blas(args) if args.compare_blas else bench_torch(cfg, args.repeats)
    else:
        bench_env(cfg, args.steps, args.sim_module)


if __name__ == "__main__":
    main()
