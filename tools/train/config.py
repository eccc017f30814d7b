"""The teacher's training configuration: YAML over the defaults below, strict (an unknown key or a
value of the wrong kind is an error naming the file and key path). Relative paths are relative to
the repository root. Every key is described in docs/training.md.

A file may start from another: `extends: OTHER.yaml` (relative to the file's own directory) loads
OTHER first and merges this file's keys over it, so a stage's config says only what it changes.
"""

import copy
import os

import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

DEFAULTS = {
    "seed": 0,
    "warm_start": "config/policies/go2_robot_lab",  # bundle: action mapping, gains and the actor to start from
    "env": {
        "scenario": "config/scenarios/pipe.yaml",
        "scenario_overrides": {},         # merged into the scenario YAML (docs/sim.md, Scenario files)
        "num_worlds": 128,
        "threads": 2,
        "episode_length_s": 20.0,
        "target_speed": [0.4, 0.8],       # m/s, drawn per episode
        "stand_share": 0.0,               # of the episodes, commanded 0 m/s instead: the robot stands
        "settle": {                       # episodes that start as burrow-controller's Walk does: from
            "share": 0.0,                 # the robot description's stand pose held under the posture
            "seconds": [1.0, 2.0],        # gains (deploy configs' posture.kp / kd) for a drawn time,
            "kp": 60.0,                   # then the policy from a zero last action
            "kd": 5.0,
            "stand_up": {                 # enabled: a settled episode first stands up as burrow-eval's
                "enabled": False,         # trials do through burrow-controller (limp, fold, rise,
                "passive_s": 0.5,         # Stand; config/deploy/sim.yaml's posture tuck_s, stand_up_s,
                "tuck_s": 1.0,            # stand_s and safety max_target_step_rad; joint_limit_margin_rad
                "stand_up_s": 2.0,        # is env's), `seconds` then counting the Stand; disabled: the
                "stand_s": 0.5,           # pose is held from the spawn
                "max_target_step_rad": 0.05,
            },
        },
        "command_accel": 0.0,             # m/s^2: each episode's speed command ramps up from 0 at this
                                          # rate, as burrow-controller's command shaper does at Walk's
                                          # start (joystick max_accel_vx, 1.0); 0: the speed from step 0
        "stuck": {                        # a walking episode that made no `distance` m of progress along
            "seconds": 0.0,               # the pipe for `seconds` ends there, with no future (as a fall):
            "distance": 0.1,              # burrow-eval's stuck rule (stuck_s); 0 s: never
        },
        "heading": 0.0,                   # rad, the pipe's axis
        "randomisation": {},              # BatchEnv's randomisation dict (docs/sim.md)
        "scan_x": [-0.45, -0.3, -0.15, 0.0, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 1.05, 1.2],
        "scan_y": [-0.5, -0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5],
        "scan_range": 1.0,
        "joint_limit_margin_rad": 0.05,   # targets clamped this far inside the joint limits, as
                                          # burrow-controller does (safety.joint_limit_margin_rad)
    },
    "curriculum": {
        "levels": 10,
        "radius": [0.5, 0.2],             # m at the first and the last level (per-level forms: curriculum.py)
        "obstacles": [0, 4],              # count at the first and the last level
        "initial_max_level": 2,           # worlds start uniformly in [0, initial_max_level]
        "up": 0.8,                        # level up past up * v * T walked
        "down": 0.4,                      # level down under down * v * T
        "wall_friction": [],              # [first, last, (from_level,) until_level]: per level; [] drawn
        "wall_friction_band": 0.05,       # an episode's wall friction: uniform within +- this of its level's
        "entrance_height": [],            # [first, last, (from_level,) until_level]: entrance step, m;
                                          # [] the scenario's
    },
    "rewards": {
        "weights": {},                    # term -> weight; see rewards.py TERMS
        "scale_by_dt": True,              # per-step reward = control period x sum(weight x term)
        "only_positive": False,           # each step's total clipped at 0 (legged_gym's
                                          # only_positive_rewards): costs above the gains make a fall pay
    },
    "observation": {
        "privileged_scales": {},          # quantity -> scale
    },
    "model": {
        "encoder_hidden": [128, 64],
        "latent": 32,
        "actor_hidden": [512, 256, 128],
        "critic_hidden": [512, 256, 128],
        "init_std": 0.2,
        "warm_start": True,               # start the actor from the warm_start bundle's weights
        "initial_weights": None,          # a run dir (its newest checkpoint) or checkpoint file: every
                                          # network and the action std start from it instead; the
                                          # optimiser, curriculum and episodes start fresh
    },
    "ppo": {
        "steps_per_iteration": 24,
        "epochs": 5,
        "minibatches": 4,
        "clip": 0.2,
        "gamma": 0.99,
        "lam": 0.95,
        "learning_rate": 1.0e-3,
        "schedule": "adaptive",           # adaptive (KL-driven, rsl_rl style) or fixed
        "desired_kl": 0.01,
        "min_learning_rate": 1.0e-5,
        "max_learning_rate": 1.0e-3,
        "value_coef": 1.0,
        "entropy_coef": 0.0,
        "max_grad_norm": 1.0,
        "critic_warmup_iterations": 0,    # iterations that train only the critic (the actor is warm)
    },
    "train": {
        "iterations": 1000,
        "checkpoint_minutes": 5.0,
        "keep_checkpoints": 3,
        "torch_threads": 1,
    },
    "eval": {
        "radii": [0.5, 0.4, 0.3, 0.25, 0.2],
        "obstacles": [0, 4],
        "trials": 16,
        "target_speed": 0.8,
        "episode_length_s": 60.0,
        "wall_friction": 0.2,
        "spawn_yaw": 0.02,                # rad: each trial starts at a yaw drawn within +- this, so a
                                          # row is not `trials` copies of one episode (0: identical)
        "spawn_jitter": [0.1, 0.02],      # m: and its spawn within +- x, y of the scenario's, as
                                          # config/eval/table3_radii.yaml's (the step meets each trial's
                                          # gait at another phase)
        "settle_s": 1.5,                  # s of env.settle's stance before each trial, as burrow-eval's
                                          # trials walk off burrow-controller's Stand (0: from the spawn)
        "stand_up": True,                 # and env.settle.stand_up's way there, as burrow-eval's trials'
                                          # (false: the stance held from the spawn)
        "command_accel": 1.0,             # m/s^2: env.command_accel of the trials, burrow-controller's
                                          # ramp (0: the speed from the first step)
    },
}

# Mappings whose keys are free (checked where they are used).
FREE_KEYS = {("env", "scenario_overrides"), ("env", "randomisation"), ("rewards", "weights"),
             ("observation", "privileged_scales")}


class ConfigError(Exception):
    pass


def deep_merge(base, overrides):
    """`base` with `overrides` merged in, mapping by mapping (neither argument is modified)."""
    out = dict(base)
    for key, value in overrides.items():
        out[key] = deep_merge(base[key], value) if isinstance(value, dict) and isinstance(base.get(key), dict) \
            else value
    return out


def _merge(defaults, values, path, where):
    out = copy.deepcopy(defaults)
    if not isinstance(values, dict):
        raise ConfigError(f"{where}: {'.'.join(path) or 'top level'}: expected a mapping")
    for key, value in values.items():
        key_path = path + (key,)
        if key not in defaults:
            raise ConfigError(f"{where}: {'.'.join(key_path)}: unknown key")
        default = defaults[key]
        if key_path in FREE_KEYS:
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: {'.'.join(key_path)}: expected a mapping")
            out[key] = deep_merge(out[key], value)  # over an extended file's (DEFAULTS' are empty)
        elif isinstance(default, dict):
            out[key] = _merge(default, value, key_path, where)
        elif isinstance(default, bool) or isinstance(value, bool):
            if not isinstance(value, bool) or not isinstance(default, bool):
                raise ConfigError(f"{where}: {'.'.join(key_path)}: expected {type(default).__name__}, got {value!r}")
            out[key] = value
        elif isinstance(default, float):
            if not isinstance(value, (int, float)):
                raise ConfigError(f"{where}: {'.'.join(key_path)}: expected a number, got {value!r}")
            out[key] = float(value)
        elif isinstance(default, int):
            if not isinstance(value, int):
                raise ConfigError(f"{where}: {'.'.join(key_path)}: expected an integer, got {value!r}")
            out[key] = value
        elif isinstance(default, list):
            if not isinstance(value, list):
                raise ConfigError(f"{where}: {'.'.join(key_path)}: expected a list, got {value!r}")
            out[key] = value
        else:  # strings and nullable paths
            if value is not None and not isinstance(value, str):
                raise ConfigError(f"{where}: {'.'.join(key_path)}: expected a string, got {value!r}")
            out[key] = value
    return out


def load(path, defaults=None):
    """The config at `path` over `defaults` (the teacher's DEFAULTS unless given, e.g. dagger.DEFAULTS)."""
    return _load(path, defaults or DEFAULTS, ())


def _load(path, defaults, chain):
    """`chain`: the files that extend this one, outermost first (a cycle is an error naming them)."""
    if os.path.abspath(path) in chain:
        raise ConfigError(f"{path}: extends itself ({' -> '.join(chain + (os.path.abspath(path),))})")
    try:
        with open(path) as f:
            values = yaml.safe_load(f) or {}
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror})") from e
    except yaml.YAMLError as e:
        raise ConfigError(f"{path}: not YAML ({e})") from e
    if isinstance(values, dict) and "extends" in values:
        values = dict(values)
        base = values.pop("extends")
        if not isinstance(base, str):
            raise ConfigError(f"{path}: extends: expected a file name, got {base!r}")
        defaults = _load(os.path.join(os.path.dirname(os.path.abspath(path)), base), defaults,
                         chain + (os.path.abspath(path),))
    return _merge(defaults, values, (), path)


def from_text(text, where, defaults=None):
    return _merge(defaults or DEFAULTS, yaml.safe_load(text) or {}, (), where)


def complete(stored, where):
    """A config saved by an older tools/train (a checkpoint's) with the keys added since at their
    defaults, for reading a run; resuming it still needs the config it was trained with."""
    return _merge(DEFAULTS, stored, (), where)


def repo_path(path):
    return path if os.path.isabs(path) else os.path.join(REPO, path)


def dump(cfg):
    return yaml.safe_dump(cfg, sort_keys=False)
