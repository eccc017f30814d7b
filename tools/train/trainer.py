"""The teacher's training loop: rollouts of every world, PPO updates, the log, checkpoints and the
resume that continues a run bit for bit (the same N iterations straight or N/2, stop, resume, N/2).
"""

import os
import time

import numpy as np
import torch

from . import bundle as bundle_module
from . import checkpoint
from . import config as config_module
from . import training_log
from .env import DONE_FELL, DONE_STUCK, TeacherEnv, import_batch_env
from .model import Teacher, warm_start
from .ppo import PPO, Rollout, sample
from .rewards import TERMS


def configure_torch(cfg):
    torch.set_num_threads(cfg["train"]["torch_threads"])
    torch.use_deterministic_algorithms(True)


def build(cfg, sim_module=None):
    """The training pieces of `cfg`, freshly initialised: (base bundle, spec, env, model, rng, generator)."""
    configure_torch(cfg)
    sim = import_batch_env(sim_module)
    base = bundle_module.load_bundle(cfg["warm_start"])
    spec = bundle_module.observation_spec(cfg)
    rng = np.random.default_rng(cfg["seed"])
    generator = torch.Generator().manual_seed(cfg["seed"])
    env = TeacherEnv(cfg, base, spec, rng, sim)
    torch.manual_seed(cfg["seed"])
    model = Teacher(bundle_module.PROPRIO, bundle_module.privileged_size(cfg), cfg["model"])
    if env.observation.size != bundle_module.PROPRIO + bundle_module.privileged_size(cfg):
        raise RuntimeError(f"observation has {env.observation.size} values, the teacher expects "
                           f"{bundle_module.PROPRIO} + {bundle_module.privileged_size(cfg)}")
    if cfg["model"]["initial_weights"]:
        load_initial_weights(model, config_module.repo_path(cfg["model"]["initial_weights"]))
    elif cfg["model"]["warm_start"]:
        bundle_module.check_warm_start_prefix(base, spec)
        warm_start(model, os.path.join(base["dir"], base["stages"][0]["model"]))
    return base, spec, env, model, rng, generator


def load_initial_weights(model, source):
    """model.initial_weights: the networks of a run's newest checkpoint (or of a checkpoint file), to
    fine-tune a run where --resume refuses (another world, another config)."""
    path = source if os.path.isfile(source) else checkpoint.latest(source)
    if path is None:
        raise config_module.ConfigError(f"model.initial_weights: {source}: neither a checkpoint file nor a run "
                                        "directory with checkpoints/")
    try:
        model.load_state_dict(checkpoint.load(path)["model"])
    except RuntimeError as e:
        first = str(e).strip().splitlines()
        raise config_module.ConfigError(f"model.initial_weights: {path}: its networks do not fit this config's "
                                        f"model ({first[1].strip() if len(first) > 1 else first[0]})") from e


def _episode_stats(episodes_list):
    """Ended episodes as [ended, succeeded, fell] per pipe radius and per curriculum level (walking
    episodes), and of the standing ones; and how many walking ones ended stuck (env.stuck)."""
    by_radius, by_level = {}, {}
    total, standing, stuck = [0, 0, 0], [0, 0, 0], 0
    for ep in episodes_list:
        for radius, level, success, reason, stood in zip(ep["radius"], ep["level"], ep["success"], ep["reason"],
                                                         ep["standing"]):
            counts = (1, int(success), int(reason == DONE_FELL))
            if stood:
                for k in range(3):
                    standing[k] += counts[k]
                continue
            for table, key in ((by_radius, f"{radius:.2f}"), (by_level, str(int(level)))):
                entry = table.setdefault(key, [0, 0, 0])
                for k in range(3):
                    entry[k] += counts[k]
            for k in range(3):
                total[k] += counts[k]
            stuck += int(reason == DONE_STUCK)
    return {"episodes": total[0], "success": total[1], "fell": total[2], "stuck": stuck, "standing_episodes": standing,
            "episodes_by_radius": dict(sorted(by_radius.items())),
            "episodes_by_level": dict(sorted(by_level.items(), key=lambda item: int(item[0])))}


def _state(iteration, env_steps, wall_s, model, ppo, rng, generator, env, cfg):
    return {"iteration": iteration, "env_steps": env_steps, "wall_s": wall_s, "config": cfg,
            "model": model.state_dict(), "ppo": ppo.state_dict(), "numpy_rng": rng.bit_generator.state,
            "torch_generator": generator.get_state(), "torch_rng": torch.get_rng_state(), "env": env.state_dict()}


def train(cfg, run_dir, resume=False, sim_module=None, stop_at=None, quiet=False):
    """Trains into run_dir; returns the path of the last checkpoint written."""
    cfg, saved, path = checkpoint.open_run(run_dir, cfg, resume, "teacher")

    base, spec, env, model, rng, generator = build(cfg, sim_module)
    ppo_cfg = cfg["ppo"]
    ppo = PPO(model, ppo_cfg, ppo_cfg["learning_rate"])
    if resume:
        model.load_state_dict(saved["model"])
        ppo.load_state_dict(saved["ppo"])
        rng.bit_generator.state = saved["numpy_rng"]
        generator.set_state(saved["torch_generator"])
        torch.set_rng_state(saved["torch_rng"])
        obs = env.load_state_dict(saved["env"])
        iteration, env_steps, wall_before = saved["iteration"], saved["env_steps"], saved["wall_s"]
        training_log.truncate(run_dir, iteration)
    else:
        obs = env.reset_all()
        iteration, env_steps, wall_before = 0, 0, 0.0

    total = cfg["train"]["iterations"]
    steps = ppo_cfg["steps_per_iteration"]
    n = env.num_worlds
    rollout = Rollout(steps, n, env.observation.size)
    progress = None if quiet else training_log.ProgressBar(total, iteration)
    schedule = checkpoint.Schedule(cfg["train"]["checkpoint_minutes"], total, stop_at)
    started = time.monotonic()
    weights = env.reward.weights * env.reward.factor
    try:
        while iteration < total:
            t0 = time.monotonic()
            obs_t = torch.from_numpy(obs)
            term_sum = np.zeros(len(TERMS))
            episodes = []
            for t in range(steps):
                actions, log_probs, means, values, std = sample(model, obs_t, generator)
                rollout.obs[t] = obs_t
                rollout.actions[t] = actions
                rollout.log_probs[t] = log_probs
                rollout.means[t] = means
                rollout.values[t] = values
                obs, reward, terminal, ended, final_obs, ep = env.step(actions.numpy())
                truncated = np.flatnonzero(ended)[~terminal[ended]]
                if len(truncated):
                    rows = ~terminal[ended]
                    with torch.no_grad():
                        bootstrap = model.value(torch.from_numpy(final_obs[rows])).numpy().astype(np.float64)
                    reward[truncated] += ppo_cfg["gamma"] * bootstrap
                rollout.rewards[t] = torch.from_numpy(reward.astype(np.float32))
                rollout.ended[t] = torch.from_numpy(ended.astype(np.float32))
                term_sum += env.last_terms.sum(axis=0)
                if ep is not None:
                    episodes.append(ep)
                obs_t = torch.from_numpy(obs)
            rollout.std = std
            with torch.no_grad():
                last_value = model.value(obs_t)
            rollout.finish(last_value, ppo_cfg["gamma"], ppo_cfg["lam"])
            t1 = time.monotonic()
            train_actor = iteration >= ppo_cfg["critic_warmup_iterations"]
            stats = ppo.update(rollout, generator, train_actor)
            t2 = time.monotonic()
            iteration += 1
            env_steps += steps * n
            mean_terms = term_sum / (steps * n)
            record = {
                "iteration": iteration, "env_steps": env_steps,
                "reward": float(rollout.rewards.mean()),
                "terms": dict(zip(TERMS, map(float, mean_terms))),
                "weighted_terms": {t: float(v) for t, v, w in zip(TERMS, mean_terms * weights, weights) if w != 0},
                "level_histogram": env.curriculum.histogram().tolist(),
                "mean_level": float(env.curriculum.level.mean()),
                "action_std": float(model.log_std.exp().mean()),
                "train_actor": train_actor,
                "ppo": stats,
                **_episode_stats(episodes),
                "wall_s": wall_before + (t2 - started), "rollout_s": t1 - t0, "update_s": t2 - t1,
                "env_steps_per_s": steps * n / (t1 - t0),
            }
            training_log.append(run_dir, record)
            if progress:
                progress.update(iteration, f"r {record['reward']:+.4f} {training_log.progress_tail(record)}")
            path = schedule.save_if_due(iteration, run_dir,
                                        lambda: _state(iteration, env_steps, record["wall_s"], model, ppo, rng,
                                                       generator, env, cfg),
                                        cfg["train"]["keep_checkpoints"]) or path
            if schedule.stopping(iteration):
                break
    finally:
        schedule.restore()
    if iteration == total:
        training_log.plot(run_dir)
    return path
