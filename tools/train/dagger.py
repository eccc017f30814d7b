"""Distilling the pipe teacher into the depth student with DAgger in burrow-sim's batch environment
(docs/training.md, "Student").

Every iteration each world runs `steps_per_iteration` control steps. At every step the teacher's
mean action on its privileged observation is the label; the world executes the teacher's action
with probability beta and the student's otherwise (beta: linear from beta_start to beta_end over
beta_iterations). The steps of one world form one sequence of the replay buffer (bounded: the
oldest sequences go first), with everything the student saw: the proprioception and its history,
the preprocessed depth frames it was given, when the head ran and when an episode began, and the
recurrent state it started from (the state stored at collection, as R2D2 does). Then `updates`
minibatches of sequences train encoder, head and actor together through the whole sequence
(truncated BPTT) on the MSE to the teacher's actions, plus `latent_weight` x the MSE of the head's
latent to the teacher's privileged latent at the head's steps.

The environment is the teacher's (TeacherEnv over the teacher run's config: its scenario, physics,
rewards, randomisation and curriculum) with the camera on at the training resolution and the
student's randomisation (camera pose, noise) added. The training resolution is the robot's
424 x 240 scaled down (camera and crop alike); the preprocessing is burrow's own through
burrow_sim_py.DepthPreprocessor, with the student bundle's depth spec scaled the same way.
"""

import copy
import math
import os
import time

import numpy as np
import torch
import yaml

import pipe_student
from pipe_student import DEPTH_OUT, HIDDEN, HISTORY, IMAGE, LATENT, PROPRIO

from . import checkpoint
from . import config as config_module
from . import evaluate
from . import training_log
from .env import TeacherEnv, import_batch_env
from .student_agent import StudentAgent
from .trainer import _episode_stats, configure_torch

ROBOT = "config/robots/go2/robot.yaml"
# Frames per encoder call in training: the activations of larger batches (~0.6 MB a frame) come from
# fresh mmaps and page faults each time; 160 frames at once took 3.2 s, in chunks of 32 0.7 s.
ENCODER_CHUNK = 32

DEFAULTS = {
    "seed": 0,
    "teacher": "",                        # teacher run dir or bundle (set by --teacher)
    "env": {
        "num_worlds": 32,
        "threads": 2,
        "episode_length_s": 20.0,
        "joint_limit_margin_rad": 0.05,   # as the teacher's: targets clamped as burrow-controller does
        "camera": {"width": 212, "height": 120},  # training resolution: the robot's 424 x 240 scaled
        "frame_drop": 0.05,               # probability that a fresh frame never reaches the student
        "scenario_overrides": {},         # merged over the teacher's
        "randomisation": {},              # merged over the teacher's (camera_* keys, docs/sim.md)
    },
    "curriculum": {
        "initial_max_level": -1,          # -1: all the teacher's levels from the start
    },
    "dagger": {
        "steps_per_iteration": 50,        # also the sequence length of BPTT
        "beta_start": 1.0,
        "beta_end": 0.0,
        "beta_iterations": 100,
        "buffer_sequences": 1024,
        "updates": 8,                     # minibatches per iteration
        "batch_sequences": 16,
        "learning_rate": 5.0e-4,
        "latent_weight": 0.0,
        "max_grad_norm": 1.0,
    },
    "train": {
        "iterations": 300,
        "checkpoint_minutes": 5.0,
        "keep_checkpoints": 2,
        "torch_threads": 1,
    },
    "eval": copy.deepcopy(config_module.DEFAULTS["eval"]),  # the teacher's keys (docs/training.md)
}


def load_config(path):
    return config_module.load(path, DEFAULTS)


# --- the teacher -----------------------------------------------------------------------------------

class Teacher:
    """A teacher run or bundle: mean action and privileged latent on its observation, its config."""

    def __init__(self, source):
        policy, self.bundle, self.spec, cfg = evaluate.load_policy(source)
        if cfg is None:
            cfg = config_module.load(os.path.join(source, "config.yaml"))
        self.cfg = cfg
        self.policy = policy
        self.encoder = policy.teacher.encoder if hasattr(policy, "teacher") else policy.encoder
        self.proprio = policy.teacher.proprio if hasattr(policy, "teacher") else policy.proprio
        if self.proprio != PROPRIO:
            raise SystemExit(f"student: teacher {source} reads {self.proprio} proprioception values, not {PROPRIO}")

    def __call__(self, obs):
        with torch.no_grad():
            x = torch.from_numpy(obs)
            latent = self.encoder(x[:, PROPRIO:]) if self.encoder is not None else torch.zeros(len(obs), LATENT)
            return self.policy(x).numpy(), latent.numpy()


def training_depth_spec(width, height):
    """pipe_student.DEPTH_SPEC for a camera of width x height: the same field of view, crop scaled."""
    depth = yaml.safe_load(pipe_student.DEPTH_SPEC)["depth"]
    camera = depth["camera"]
    factor = width / camera["width"]
    crop = {k: v * factor for k, v in depth["crop"].items()}
    if abs(height / camera["height"] - factor) > 1e-9 or any(abs(v - round(v)) > 1e-9 for v in crop.values()):
        raise ValueError(f"env.camera {width} x {height}: must be {camera['width']} x {camera['height']} scaled by a "
                         f"factor that keeps the crop {depth['crop']} whole")
    depth["camera"] = dict(camera, width=width, height=height)
    depth["crop"] = {k: int(round(v)) for k, v in crop.items()}
    flow = lambda v: yaml.safe_dump(v, default_flow_style=True, sort_keys=False, width=1000).strip() \
        if isinstance(v, (dict, list)) else str(v)  # noqa: E731
    return "depth:\n" + "\n".join(f"  {k}: {flow(v)}" for k, v in depth.items())


def env_config(teacher_cfg, cfg):
    """The teacher's config with the student's env, curriculum and eval settings over it."""
    out = copy.deepcopy(teacher_cfg)
    out["seed"] = cfg["seed"]
    env, s = out["env"], cfg["env"]
    for key in ("num_worlds", "threads", "episode_length_s", "joint_limit_margin_rad"):
        env[key] = s[key]
    camera = {"enabled": True, "width": s["camera"]["width"], "height": s["camera"]["height"]}
    merge = config_module.deep_merge
    env["scenario_overrides"] = merge(merge(env["scenario_overrides"], {"camera": camera}), s["scenario_overrides"])
    env["randomisation"] = dict(env["randomisation"], **s["randomisation"])
    level = cfg["curriculum"]["initial_max_level"]
    out["curriculum"]["initial_max_level"] = out["curriculum"]["levels"] - 1 if level < 0 else level
    out["eval"] = copy.deepcopy(cfg["eval"])
    return out


def beta(cfg, iteration):
    d = cfg["dagger"]
    t = min(1.0, iteration / max(1, d["beta_iterations"]))
    return d["beta_start"] + (d["beta_end"] - d["beta_start"]) * t


# --- the replay buffer -----------------------------------------------------------------------------

class SequenceBuffer:
    """The last `capacity` sequences of T steps (one per world and iteration); up to `frames` depth
    images per sequence (a world that would get more in one sequence loses the extra frames, in the
    rollout too, so the buffer holds exactly what the student saw)."""

    FIELDS = {  # name: (shape after [capacity], dtype)
        "history": ((HISTORY, PROPRIO), np.float32), "proprio": ((PROPRIO,), np.float32),
        "action": ((12,), np.float32), "teacher_latent": ((LATENT,), np.float32),
        "start": ((), np.bool_), "head_due": ((), np.bool_), "frame_slot": ((), np.int16),
    }

    def __init__(self, capacity, steps, frames):
        self.capacity, self.steps, self.frames = capacity, steps, frames
        self.data = {k: np.zeros((capacity, steps) + shape, dtype) for k, (shape, dtype) in self.FIELDS.items()}
        self.data["images"] = np.zeros((capacity, frames) + IMAGE, np.float32)
        self.data["hidden0"] = np.zeros((capacity, HIDDEN), np.float32)
        self.data["latent0"] = np.zeros((capacity, LATENT), np.float32)
        self.data["depth_out0"] = np.zeros((capacity, DEPTH_OUT), np.float32)
        self.size = 0
        self.next = 0

    def add(self, chunk):
        """Appends the sequences of `chunk` (name -> [n, ...] arrays, the buffer's fields)."""
        n = len(chunk["hidden0"])
        rows = (self.next + np.arange(n)) % self.capacity
        for key, value in chunk.items():
            self.data[key][rows] = value
        self.next = int((self.next + n) % self.capacity)
        self.size = min(self.capacity, self.size + n)

    def batch(self, rows):
        return {k: torch.from_numpy(v[rows]) for k, v in self.data.items()}

    def state_dict(self):
        # Views: a checkpoint is written before the buffer changes again (saving copies them anyway).
        return {"size": self.size, "next": self.next, "data": {k: v[:self.size] for k, v in self.data.items()}}

    def load_state_dict(self, state):
        self.size, self.next = state["size"], state["next"]
        for key, value in state["data"].items():
            self.data[key][:self.size] = value


def sequence_loss(student, batch, latent_weight):
    """(total, action MSE, latent MSE) of the student over a batch of sequences, unrolled as it ran."""
    history, proprio = batch["history"], batch["proprio"]
    b, t_len = proprio.shape[:2]
    slot = batch["frame_slot"].long()
    used = torch.nonzero(slot >= 0)
    latents = torch.zeros(b * t_len, LATENT)
    if len(used):
        images = batch["images"][used[:, 0], slot[used[:, 0], used[:, 1]]]
        encoded = torch.cat([student.encoder(images[k:k + ENCODER_CHUNK, None])
                             for k in range(0, len(images), ENCODER_CHUNK)])
        latents = latents.index_copy(0, used[:, 0] * t_len + used[:, 1], encoded)
    latents = latents.view(b, t_len, LATENT)
    fresh = (slot >= 0)[..., None]
    h = batch["hidden0"][None]
    latent, out = batch["latent0"], batch["depth_out0"]
    outs = []
    for t in range(t_len):
        keep = (~batch["start"][:, t]).float()[:, None]
        h, latent, out = h * keep[None], latent * keep, out * keep
        latent = torch.where(fresh[:, t], latents[:, t], latent)
        due = batch["head_due"][:, t][:, None]
        new_out, new_h = student.head(latent, proprio[:, t], h)
        out = torch.where(due, new_out, out)
        h = torch.where(due[None], new_h, h)
        outs.append(out)
    outs = torch.stack(outs, dim=1)
    actions = student.actor(history.reshape(b * t_len, HISTORY, PROPRIO), outs.reshape(b * t_len, DEPTH_OUT))
    action_loss = torch.mean((actions.view(b, t_len, 12) - batch["action"]) ** 2)
    due = batch["head_due"]
    latent_loss = torch.mean((outs[..., :LATENT][due] - batch["teacher_latent"][due]) ** 2) if due.any() \
        else torch.zeros(())
    return action_loss + latent_weight * latent_loss, action_loss, latent_loss


# --- the run ---------------------------------------------------------------------------------------

class Distillation:
    """The pieces of a run: teacher, env, student, agent, buffer, optimiser and random streams."""

    def __init__(self, cfg, run_dir, sim_module=None):
        configure_torch(cfg)
        self.cfg = cfg
        self.teacher = Teacher(config_module.repo_path(cfg["teacher"]))
        self.env_cfg = env_config(self.teacher.cfg, cfg)
        sim = import_batch_env(sim_module)
        self.rng = np.random.default_rng(cfg["seed"])               # episodes (TeacherEnv)
        self.mix_rng = np.random.default_rng(cfg["seed"] + 17)      # beta mixing and frame drops
        self.generator = torch.Generator().manual_seed(cfg["seed"])  # minibatches
        self.env = TeacherEnv(self.env_cfg, self.teacher.bundle, self.teacher.spec, self.rng, sim, depth=True)
        torch.manual_seed(cfg["seed"])
        self.student = pipe_student.Student()
        self.bundle_dir = os.path.join(run_dir, "training_bundle")
        write_training_bundle(self.student, self.bundle_dir, cfg)
        self.check_action_mapping(self.bundle_dir)
        n = self.env.num_worlds
        self.agent = StudentAgent(self.student, self.bundle_dir, config_module.repo_path(ROBOT), n, sim,
                                  float(self.teacher.bundle["control_hz"]))
        d = cfg["dagger"]
        self.steps = d["steps_per_iteration"]
        self.frames_per_sequence = self.steps // self.agent.head_every + 3
        self.buffer = SequenceBuffer(d["buffer_sequences"], self.steps, self.frames_per_sequence)
        self.optimizer = torch.optim.Adam(self.student.parameters(), lr=d["learning_rate"])

    def check_action_mapping(self, bundle_dir):
        """The student's actions must mean what the teacher's do (same pose, scale, clip, gains)."""
        from . import bundle as bundle_module
        from .policy_io import ActionMapping
        mine = ActionMapping(bundle_module.load_bundle(bundle_dir), 1)
        theirs = ActionMapping(self.teacher.bundle, 1)
        for key in ("sdk_index", "default_pose", "scale", "clip_max", "alpha", "kp", "kd"):
            if not np.array_equal(getattr(mine, key), getattr(theirs, key)):
                raise SystemExit(f"student: the student bundle's action mapping ({key}) differs from the teacher's")

    def observe(self, obs, keep):
        env = self.env.env
        return self.agent.observe(obs[:, :PROPRIO], self.env.age, env.depth, env.depth_fresh, keep)

    def state_dict(self):
        return {"student": self.student.state_dict(), "optimizer": self.optimizer.state_dict(),
                "numpy_rng": self.rng.bit_generator.state, "mix_rng": self.mix_rng.bit_generator.state,
                "torch_generator": self.generator.get_state(), "torch_rng": torch.get_rng_state(),
                "env": self.env.state_dict(), "agent": self.agent.state_dict(), "buffer": self.buffer.state_dict()}

    def load_state_dict(self, state):
        self.student.load_state_dict(state["student"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.rng.bit_generator.state = state["numpy_rng"]
        self.mix_rng.bit_generator.state = state["mix_rng"]
        self.generator.set_state(state["torch_generator"])
        torch.set_rng_state(state["torch_rng"])
        obs = self.env.load_state_dict(state["env"])
        self.agent.load_state_dict(state["agent"])
        self.buffer.load_state_dict(state["buffer"])
        return obs

    def rollout(self, obs, mix):
        """One iteration of every world; returns (obs, chunk for the buffer, statistics)."""
        n, steps = self.env.num_worlds, self.steps
        agent = self.agent
        chunk = {k: np.zeros((n, steps) + shape, dtype) for k, (shape, dtype) in SequenceBuffer.FIELDS.items()}
        chunk["frame_slot"][:] = -1
        chunk["images"] = np.zeros((n, self.frames_per_sequence) + IMAGE, np.float32)
        used = np.zeros(n, np.int64)
        episodes, squared_error, teacher_steps, dropped = [], 0.0, 0, 0
        fresh, head_due, start = self.pending
        chunk["hidden0"], chunk["latent0"], chunk["depth_out0"] = \
            agent.hidden.copy(), agent.latent.copy(), agent.depth_out.copy()
        for t in range(steps):
            proprio = obs[:, :PROPRIO]
            label, teacher_latent = self.teacher(obs)
            action = agent.act(proprio, fresh, head_due)
            squared_error += float(np.sum((action - label) ** 2))
            chunk["history"][:, t] = agent.history
            chunk["proprio"][:, t] = proprio
            chunk["action"][:, t] = label
            chunk["teacher_latent"][:, t] = teacher_latent
            chunk["start"][:, t] = start
            chunk["head_due"][:, t] = head_due
            for w in np.flatnonzero(fresh):
                chunk["frame_slot"][w, t] = used[w]
                chunk["images"][w, used[w]] = agent.image[w]
                used[w] += 1
            by_teacher = self.mix_rng.random(n) < mix
            teacher_steps += int(by_teacher.sum())
            obs, _, _, _, _, ep = self.env.step(np.where(by_teacher[:, None], label, action))
            if ep is not None:
                episodes.append(ep)
            drop = self.mix_rng.random(n) < self.cfg["env"]["frame_drop"]
            # The last step's frame belongs to the next sequence, which has room for it.
            keep = ~drop & ((used < self.frames_per_sequence) | (t == steps - 1))
            dropped += int(np.sum((self.env.env.depth_fresh == 1) & ~keep))
            fresh, head_due, start = self.observe(obs, keep)
        self.pending = (fresh, head_due, start)
        stats = {"rollout_action_mse": squared_error / (n * steps * 12),
                 "teacher_fraction": teacher_steps / (n * steps),
                 "frames_dropped": dropped, **_episode_stats(episodes)}
        return obs, chunk, stats

    def update(self):
        d = self.cfg["dagger"]
        losses = []
        for _ in range(d["updates"]):
            rows = torch.randint(0, self.buffer.size, (min(d["batch_sequences"], self.buffer.size),),
                                 generator=self.generator).numpy()
            total, action_loss, latent_loss = sequence_loss(self.student, self.buffer.batch(rows), d["latent_weight"])
            self.optimizer.zero_grad()
            total.backward()
            torch.nn.utils.clip_grad_norm_(self.student.parameters(), d["max_grad_norm"])
            self.optimizer.step()
            losses.append((float(total), float(action_loss), float(latent_loss)))
        losses = np.array(losses)
        return {"loss": float(losses[:, 0].mean()), "action_loss": float(losses[:, 1].mean()),
                "latent_loss": float(losses[:, 2].mean()), "first_loss": float(losses[0, 0]),
                "last_loss": float(losses[-1, 0])}


def write_training_bundle(student, out_dir, cfg):
    """The student bundle at the training camera's resolution: what the training preprocessors load."""
    camera = cfg["env"]["camera"]
    pipe_student.write_bundle(student, out_dir, "go2_pipe_student_training",
                              "The student at tools/train's training camera resolution (the preprocessing's "
                              "spec during distillation); the weights in it are the initial ones.",
                              depth_spec=training_depth_spec(camera["width"], camera["height"]))


def train(cfg, run_dir, resume=False, sim_module=None, stop_at=None, quiet=False):
    """Distils into run_dir; returns the path of the last checkpoint written."""
    if not resume and not (cfg and cfg["teacher"]):
        raise SystemExit("student: no teacher (--teacher RUN_DIR|BUNDLE_DIR)")
    cfg, saved, path = checkpoint.open_run(run_dir, cfg, resume, "student")

    run = Distillation(cfg, run_dir, sim_module)
    n = run.env.num_worlds
    if resume:
        obs = run.load_state_dict(saved["state"])
        run.pending = saved["pending"]
        iteration, env_steps, wall_before = saved["iteration"], saved["env_steps"], saved["wall_s"]
        training_log.truncate(run_dir, iteration)
    else:
        obs = run.env.reset_all()
        run.pending = run.observe(obs, np.ones(n, bool))
        iteration, env_steps, wall_before = 0, 0, 0.0

    total = cfg["train"]["iterations"]
    progress = None if quiet else training_log.ProgressBar(total, iteration, label="student")
    schedule = checkpoint.Schedule(cfg["train"]["checkpoint_minutes"], total, stop_at)
    started = time.monotonic()
    try:
        while iteration < total:
            t0 = time.monotonic()
            mix = beta(cfg, iteration)
            obs, chunk, stats = run.rollout(obs, mix)
            run.buffer.add(chunk)
            t1 = time.monotonic()
            losses = run.update()
            t2 = time.monotonic()
            iteration += 1
            env_steps += run.steps * n
            record = {"iteration": iteration, "env_steps": env_steps, "beta": mix, **losses, **stats,
                      "buffer_sequences": run.buffer.size,
                      "level_histogram": run.env.curriculum.histogram().tolist(),
                      "mean_level": float(run.env.curriculum.level.mean()),
                      "wall_s": wall_before + (t2 - started), "rollout_s": t1 - t0, "update_s": t2 - t1,
                      "env_steps_per_s": run.steps * n / (t1 - t0)}
            if not all(math.isfinite(record[k]) for k in ("loss", "action_loss", "latent_loss")):
                raise SystemExit(f"student: iteration {iteration}: the loss is not finite ({losses})")
            training_log.append(run_dir, record)
            if progress:
                progress.update(iteration, f"loss {record['loss']:.4f} beta {mix:.2f} "
                                           f"{training_log.progress_tail(record)}")
            path = schedule.save_if_due(iteration, run_dir,
                                        lambda: {"iteration": iteration, "env_steps": env_steps,
                                                 "wall_s": record["wall_s"], "config": cfg,
                                                 "state": run.state_dict(), "pending": run.pending},
                                        cfg["train"]["keep_checkpoints"]) or path
            if schedule.stopping(iteration):
                break
    finally:
        schedule.restore()
    if iteration == total:
        plot(run_dir)
    return path


def load_student(run_dir):
    """(Student with the run's last weights, checkpoint state)."""
    path = checkpoint.latest(run_dir)
    if path is None:
        raise SystemExit(f"student: no checkpoint in {run_dir}")
    state = checkpoint.load(path)
    student = pipe_student.Student()
    student.load_state_dict(state["state"]["student"])
    return student.eval(), state


def plot(run_dir):
    """RUN_DIR/plots/student.png: losses, beta and the on-policy error, curriculum, speed."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    records = training_log.read(run_dir)
    if not records:
        return []
    os.makedirs(os.path.join(run_dir, "plots"), exist_ok=True)
    it = np.array([r["iteration"] for r in records])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    for key in ("loss", "action_loss", "latent_loss", "rollout_action_mse"):
        axes[0, 0].plot(it, [max(r[key], 1e-12) for r in records], label=key)
    axes[0, 0].set_yscale("log")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title("losses (buffer) and student-vs-teacher MSE (rollout)")
    axes[0, 1].plot(it, [r["beta"] for r in records], label="beta")
    axes[0, 1].plot(it, [r["teacher_fraction"] for r in records], label="teacher's steps")
    axes[0, 1].plot(it, [r["success"] / max(1, r["episodes"]) for r in records], label="episode success")
    axes[0, 1].legend(fontsize=7)
    axes[0, 1].set_title("mixing and success")
    axes[1, 0].plot(it, [r["mean_level"] for r in records])
    axes[1, 0].set_title("mean curriculum level")
    axes[1, 1].plot(it, [r["env_steps_per_s"] for r in records])
    axes[1, 1].set_title("environment steps per second (rollout, depth on)")
    for ax in axes.flat:
        ax.set_xlabel("iteration")
    fig.tight_layout()
    path = os.path.join(run_dir, "plots", "student.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


def evaluate_run(run_dir, sim_module=None, trials=None, quiet=False, camera_noise=None, frame_drop=0.0):
    """teacher eval's rows (evaluate.run_rows) for the run's student at its training resolution; with
    depth noise k `camera_noise` (the scenario's camera.noise_per_m2) and a fraction of frames dropped."""
    student, state = load_student(run_dir)
    cfg = state["config"]
    configure_torch(cfg)
    teacher = Teacher(config_module.repo_path(cfg["teacher"]))
    ecfg = env_config(teacher.cfg, cfg)
    if camera_noise is not None:
        ecfg["env"]["scenario_overrides"]["camera"]["noise_per_m2"] = float(camera_noise)
    sim = import_batch_env(sim_module)
    agents = {}
    drops = np.random.default_rng(cfg["seed"] + 29)

    def act(obs, env):
        if "agent" not in agents:
            agents["agent"] = StudentAgent(student, os.path.join(run_dir, "training_bundle"),
                                           config_module.repo_path(ROBOT), env.num_worlds, sim,
                                           float(teacher.bundle["control_hz"]))
        agent = agents["agent"]
        proprio = obs[:, :PROPRIO]
        keep = drops.random(env.num_worlds) >= frame_drop
        fresh, head_due, _ = agent.observe(proprio, env.age, env.env.depth, env.env.depth_fresh, keep)
        return agent.act(proprio, fresh, head_due)
    return evaluate.run_rows(act, ecfg, teacher.bundle, teacher.spec, sim_module, trials, quiet, depth=True,
                             label="student eval"), ecfg
