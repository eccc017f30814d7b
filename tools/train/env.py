"""The teacher's training environment over burrow-sim's batch interface (burrow_sim_py.BatchEnv):
observations and PD targets through the bundle's own terms and action mapping (policy_io), rewards
(rewards), the curriculum's pipes at every reset (curriculum), and what a bit-exact resume needs.

The batch environment cannot save its physics state, so a checkpoint stores, for every world, how
its current episode was reset (seed, pipe, speed) and the PD targets it was given since; restoring
replays them (a reset world stepped with the same float32 targets gives the same bits, docs/sim.md
"Threads and determinism"), at most one episode of steps.
"""

import os
import sys

import numpy as np
import yaml

from . import config as config_module
from .curriculum import Curriculum
from .policy_io import ActionMapping, Observation
from .rewards import ENV_TERMS, Reward

DONE_FELL, DONE_TIMEOUT, DONE_PASSED_EXIT, DONE_SIM_FAILURE = 1, 2, 3, 4  # BatchEnv::DoneReason
DONE_STUCK = 5  # env.stuck: ended here, not by the batch environment


def import_batch_env(module_dir=None):
    """burrow_sim_py from `module_dir`, $BURROW_SIM_PY or <repo>/build/python."""
    path = module_dir or os.environ.get("BURROW_SIM_PY") or os.path.join(config_module.REPO, "build", "python")
    if path not in sys.path:
        sys.path.insert(0, path)
    try:
        import burrow_sim_py
    except ImportError as e:
        raise SystemExit(f"tools/train: cannot import burrow_sim_py from {path} ({e}); build the target "
                         "burrow_sim_py and pass --sim-module <build>/python") from e
    return burrow_sim_py


def scenario_text(env_cfg):
    """The scenario file with the config's overrides merged in, as YAML text."""
    path = config_module.repo_path(env_cfg["scenario"])
    with open(path) as f:
        scenario = yaml.safe_load(f)
    return yaml.safe_dump(config_module.deep_merge(scenario, env_cfg["scenario_overrides"]), sort_keys=False), path


def stand_up_options(env_cfg):
    """BatchEnv's stand_up argument from env.settle.stand_up: None when disabled."""
    up = env_cfg["settle"]["stand_up"]
    if not up["enabled"]:
        return None
    return {"passive_s": float(up["passive_s"]), "tuck_s": float(up["tuck_s"]), "stand_up_s": float(up["stand_up_s"]),
            "stand_s": float(up["stand_s"]), "max_target_step": float(up["max_target_step_rad"]),
            "joint_limit_margin": float(env_cfg["joint_limit_margin_rad"])}


class TeacherEnv:
    def __init__(self, cfg, bundle, observation_spec, rng, sim, episode_length_s=None, curriculum=True, depth=False):
        env_cfg = cfg["env"]
        text, path = scenario_text(env_cfg)
        self.episode_length_s = float(episode_length_s or env_cfg["episode_length_s"])
        self.env = sim.BatchEnv(scenario_yaml=text, scenario_name=path, num_worlds=env_cfg["num_worlds"],
                                threads=env_cfg["threads"], control_hz=float(bundle["control_hz"]),
                                episode_length_s=self.episode_length_s, privileged=True, depth=depth,
                                seed=cfg["seed"], randomisation=env_cfg["randomisation"],
                                scan_x=env_cfg["scan_x"], scan_y=env_cfg["scan_y"],
                                scan_range=env_cfg["scan_range"], settle_kp=env_cfg["settle"]["kp"],
                                settle_kd=env_cfg["settle"]["kd"], stand_up=stand_up_options(env_cfg))
        if list(self.env.reward_names) != ENV_TERMS:
            raise RuntimeError(f"the batch environment's reward terms are {self.env.reward_names}, not {ENV_TERMS}")
        n = self.num_worlds = self.env.num_worlds
        self.flat = yaml.safe_load(text)["world"]["type"] == "flat"  # no pipe: radius and obstacles unused
        self.rng = rng
        self.speed_range = env_cfg["target_speed"]
        self.stand_share = float(env_cfg["stand_share"])
        if not 0.0 <= self.stand_share <= 1.0:
            raise config_module.ConfigError(f"env.stand_share: expected a share in [0, 1], got {self.stand_share}")
        settle = env_cfg["settle"]
        self.settle_share = float(settle["share"])
        self.settle_range = [float(v) for v in settle["seconds"]]
        if not 0.0 <= self.settle_share <= 1.0:
            raise config_module.ConfigError(f"env.settle.share: expected a share in [0, 1], got {self.settle_share}")
        if len(self.settle_range) != 2 or not 0.0 <= self.settle_range[0] <= self.settle_range[1] <= 10.0:
            raise config_module.ConfigError(f"env.settle.seconds: expected [lo, hi] within [0, 10] s, "
                                            f"got {settle['seconds']}")
        self.command_accel = float(env_cfg["command_accel"])
        if not self.command_accel >= 0.0:
            raise config_module.ConfigError(f"env.command_accel: expected >= 0 m/s^2, got {self.command_accel}")
        self.heading = float(env_cfg["heading"])
        self.action = ActionMapping(bundle, n, self.env.joint_position_limits, env_cfg["joint_limit_margin_rad"])
        self.env.kp[:] = self.action.kp
        self.env.kd[:] = self.action.kd
        self.observation = Observation(observation_spec, bundle, len(env_cfg["scan_x"]) * len(env_cfg["scan_y"]))
        self.reward = Reward(cfg["rewards"]["weights"], cfg["rewards"]["scale_by_dt"], self.env.control_period,
                             self.action.default_pose[np.argsort(self.action.sdk_index)],
                             cfg["rewards"]["only_positive"])
        self.curriculum = Curriculum(cfg["curriculum"], n, rng) if curriculum else None
        self.max_steps = int(round(self.episode_length_s / self.env.control_period)) + 1
        # How each world's current episode began, and the targets since: what a resume replays.
        self.reset_seed = np.zeros(n, np.uint64)
        self.radius = np.zeros(n, np.float64)
        self.obstacles = np.zeros(n, np.int64)
        self.entrance_height = np.full(n, np.nan)  # nan: the scenario's
        self.wall_friction = np.full(n, np.nan)    # nan: drawn by the env
        self.target_speed = np.zeros(n, np.float32)
        self.settle_s = np.zeros(n, np.float64)
        self.age = np.zeros(n, np.int64)
        # env.stuck: the progress of the last `distance` made, and the step it was made at.
        self.stuck_steps = int(round(float(env_cfg["stuck"]["seconds"]) / self.env.control_period))
        self.stuck_distance = float(env_cfg["stuck"]["distance"])
        if self.stuck_steps < 0 or not self.stuck_distance > 0:
            raise config_module.ConfigError(f"env.stuck: expected seconds >= 0 and distance > 0 m, "
                                            f"got {env_cfg['stuck']}")
        self.stuck_progress = np.zeros(n, np.float64)
        self.stuck_age = np.zeros(n, np.int64)
        self.targets = np.zeros((n, self.max_steps, 12), np.float32)
        # Episode statistics.
        self.start_progress = np.zeros(n, np.float64)
        self.obs = np.zeros((n, self.observation.size), np.float32)
        self.last_terms = np.zeros((n, len(self.reward.weights)), np.float64)  # of the last step

    # --- episodes -------------------------------------------------------------------------------

    def draw_episodes(self, worlds, radius=None, obstacles=None):
        """Seeds, pipes and speeds for new episodes of `worlds` (curriculum levels unless given)."""
        count = len(worlds)
        self.reset_seed[worlds] = self.rng.integers(0, 2 ** 62, size=count, dtype=np.uint64)
        if self.flat:
            radius, obstacles = 0.0, 0
        elif radius is None:
            level = self.curriculum.level[worlds]
            radius, obstacles = self.curriculum.radius[level], self.curriculum.obstacles[level]
        self.radius[worlds] = radius
        self.obstacles[worlds] = obstacles
        if self.curriculum is not None and not self.flat:
            if self.curriculum.entrance_height is not None:
                self.entrance_height[worlds] = self.curriculum.entrance_height[self.curriculum.level[worlds]]
            friction = self.curriculum.wall_friction_for(worlds, self.rng)
            if friction is not None:
                self.wall_friction[worlds] = friction
        lo, hi = self.speed_range
        speed = self.rng.uniform(lo, hi, size=count).astype(np.float32)
        if self.stand_share > 0:  # drawn only then: a config without standing episodes draws as before
            speed[self.rng.random(count) < self.stand_share] = 0.0
        self.target_speed[worlds] = speed
        if self.settle_share > 0:  # as stand_share: drawn only then
            settles = self.rng.random(count) < self.settle_share
            self.settle_s[worlds] = np.where(settles, self.rng.uniform(*self.settle_range, size=count), 0.0)

    def _reset_worlds(self, worlds):
        """Resets `worlds` to the episodes recorded for them (draw_episodes or a checkpoint)."""
        if len(worlds) == 0:
            return
        self.age[worlds] = 0
        self.env.target_speed[worlds] = self._commanded_speed(worlds)  # before the reset's observation
        self.env.heading[worlds] = self.heading
        seeds = [int(s) for s in self.reset_seed[worlds]]
        settle_s = [float(s) for s in self.settle_s[worlds]]
        if self.flat:
            self.env.reset(worlds, seeds=seeds, settle_s=settle_s)
        else:
            optional = lambda values: None if np.isnan(values).all() else [float(v) for v in values]  # noqa: E731
            self.env.reset(worlds, seeds=seeds, radius=[float(r) for r in self.radius[worlds]],
                           obstacle_count=[int(c) for c in self.obstacles[worlds]],
                           entrance_height=optional(self.entrance_height[worlds]),
                           wall_friction=optional(self.wall_friction[worlds]), settle_s=settle_s)
        self.action.reset(worlds)
        self.start_progress[worlds] = self.env.progress[worlds]
        self.stuck_progress[worlds] = self.start_progress[worlds]
        self.stuck_age[worlds] = 0

    def _commanded_speed(self, worlds):
        """The speed command of `worlds` for the observation of their next step: burrow-controller's
        shaper ramps it from 0 by command_accel x the control period a cycle (the first Walk cycle
        already one increment up). Set before each step, it is also the one the step's reward and
        the observation after it are computed with."""
        if self.command_accel == 0.0:
            return self.target_speed[worlds]
        ramp = self.command_accel * self.env.control_period * (self.age[worlds] + 1)
        return np.minimum(self.target_speed[worlds], ramp).astype(np.float32)

    def _stuck(self):
        """The walking worlds that made no stuck_distance of progress in the last stuck_steps (env.stuck)."""
        if self.stuck_steps == 0:
            return np.zeros(self.num_worlds, bool)
        progress = self.env.progress.astype(np.float64)
        moved = progress >= self.stuck_progress + self.stuck_distance
        self.stuck_progress[moved] = progress[moved]
        self.stuck_age[moved] = self.age[moved]
        return (self.target_speed > 0) & (self.age - self.stuck_age >= self.stuck_steps)

    def _new_episodes(self, worlds, radius=None, obstacles=None):
        self.draw_episodes(worlds, radius, obstacles)
        self._reset_worlds(worlds)

    def reset_all(self, radius=None, obstacles=None):
        self._new_episodes(np.arange(self.num_worlds), radius, obstacles)
        return self.build_observation()

    def build_observation(self):
        return self.observation.build(self.env, self.action.last_action, self.obs)

    # --- stepping -------------------------------------------------------------------------------

    def step(self, raw_action, auto_reset=True):
        """One control step with raw policy actions [N, 12] (policy order).

        Returns (obs, reward, terminal, ended, final_obs, episodes): the next observation (with
        auto_reset, the worlds whose episode ended show their next episode's first one), the reward,
        terminal (fell or sim failure: no future), ended (any episode end), the observation the ended
        worlds ended in, and the statistics of the episodes that ended (a dict of arrays, or None).
        Without auto_reset ended worlds stay as they are (done, still stepped) and episodes is None.
        """
        previous = self.action.last_action.copy()
        q_des = self.action.targets(raw_action)
        rows = np.arange(self.num_worlds)
        self.targets[rows, np.minimum(self.age, self.max_steps - 1)] = q_des
        self.age += 1
        self.env.target_speed[:] = self._commanded_speed(rows)
        self.env.step(q_des)
        terms = self.reward.terms(self.env, self.action.last_action, previous)
        reward = self.reward.total(terms)
        self.last_terms = terms
        obs = self.build_observation()
        stuck = self._stuck() if auto_reset else np.zeros(self.num_worlds, bool)
        done = np.flatnonzero(self.env.done | stuck)
        reason = np.where(stuck[done] & ~self.env.done[done], DONE_STUCK, self.env.done_reason[done])
        terminal = np.zeros(self.num_worlds, bool)
        terminal[done] = (reason == DONE_FELL) | (reason == DONE_SIM_FAILURE) | (reason == DONE_STUCK)
        ended = np.zeros(self.num_worlds, bool)
        ended[done] = True
        final_obs = obs[done].copy()
        if len(done) == 0 or not auto_reset:
            return obs, reward, terminal, ended, final_obs, None
        walked = self.env.progress[done].astype(np.float64) - self.start_progress[done]
        speed = self.target_speed[done].astype(np.float64)
        moving = speed > 0
        episodes = {"radius": self.radius[done].copy(), "obstacles": self.obstacles[done].copy(),
                    "walked": walked, "reason": reason.copy(), "steps": self.age[done].copy(),
                    "level": self.curriculum.level[done].copy(), "standing": ~moving}
        # A standing episode succeeds by lasting and leaves its world's level where it is.
        success = reason == DONE_TIMEOUT
        success[moving] = self.curriculum.update(done[moving], walked[moving], speed[moving], self.episode_length_s,
                                                 (reason == DONE_PASSED_EXIT)[moving], self.rng)
        episodes["success"] = success
        self._new_episodes(done)
        return self.build_observation(), reward, terminal, ended, final_obs, episodes

    # --- checkpoints ----------------------------------------------------------------------------

    def state_dict(self):
        return {
            "reset_seed": self.reset_seed.copy(), "radius": self.radius.copy(), "obstacles": self.obstacles.copy(),
            "entrance_height": self.entrance_height.copy(), "wall_friction": self.wall_friction.copy(),
            "target_speed": self.target_speed.copy(), "settle_s": self.settle_s.copy(), "age": self.age.copy(),
            "targets": [self.targets[i, :self.age[i]].copy() for i in range(self.num_worlds)],
            "last_action": self.action.last_action.copy(), "filtered": self.action.filtered.copy(),
            "start_progress": self.start_progress.copy(),
            "stuck_progress": self.stuck_progress.copy(), "stuck_age": self.stuck_age.copy(),
            "curriculum": self.curriculum.state_dict() if self.curriculum is not None else None,
            "obs": self.build_observation().copy(),  # of the current state, for the replay check
        }

    def load_state_dict(self, state):
        """Replays every world's current episode; raises if the result is not the saved state, bit for bit."""
        self.reset_seed[:] = state["reset_seed"]
        self.radius[:] = state["radius"]
        self.obstacles[:] = state["obstacles"]
        self.entrance_height[:] = state["entrance_height"]
        self.wall_friction[:] = state["wall_friction"]
        self.target_speed[:] = state["target_speed"]
        self.settle_s[:] = state.get("settle_s", 0.0)  # checkpoints from before env.settle: none
        age = np.asarray(state["age"], np.int64)
        longest = int(age.max())
        hold = np.tile(self.action.default_pose[np.argsort(self.action.sdk_index)].astype(np.float32),
                       (self.num_worlds, 1))
        # World i starts at replay step longest - age[i], so that every world ends at its age.
        for k in range(longest + 1):
            starting = np.flatnonzero(longest - age == k)
            self._reset_worlds(starting)
            if k == longest:
                break
            q_des = hold.copy()
            for i in np.flatnonzero(longest - age <= k):
                q_des[i] = state["targets"][i][k - (longest - age[i])]
            self.age += 1
            self.env.target_speed[:] = self._commanded_speed(np.arange(self.num_worlds))
            self.env.step(q_des)
        self.age[:] = age
        if not np.array_equal(self.env.episode_step, age):
            raise RuntimeError("resume: the replayed episodes are not at the checkpoint's steps")
        for i in range(self.num_worlds):
            self.targets[i, :age[i]] = state["targets"][i]
        self.action.last_action[:] = state["last_action"]
        self.action.filtered[:] = state["filtered"]
        self.start_progress[:] = state["start_progress"]
        self.stuck_progress[:] = state.get("stuck_progress", self.start_progress)  # before env.stuck: unused
        self.stuck_age[:] = state.get("stuck_age", 0)
        if self.curriculum is not None:
            self.curriculum.load_state_dict(state["curriculum"])
        obs = self.build_observation()
        if obs.tobytes() != np.asarray(state["obs"]).tobytes():
            raise RuntimeError("resume: the replayed worlds differ from the checkpoint (observation bits); "
                               "the batch environment is not deterministic here")
        return obs
