"""The teacher as a policy bundle (docs/policy-bundles.md): the observation it is trained on (the
pipe student's 49 proprioception terms, tools/pipe_student.py PROPRIO_TERMS, then the privileged
terms) and the policy.yaml that declares it, in the style of pipe_student.write_bundle. The action
mapping, gains, joints and command ranges are the warm-start bundle's, so the teacher's actions
mean what the blind walker's meant.
"""

import os

import yaml

from pipe_student import PROPRIO, PROPRIO_TERMS, folded_description

from . import config as config_module

# Privileged quantities in the order the teacher's observation has them.
PRIVILEGED_ORDER = ["scan_down", "scan_up", "base_lin_vel", "friction", "added_mass", "motor_strength"]
OBSERVATION_CLIP = 100.0


def load_bundle(bundle_dir):
    """A bundle's policy.yaml as a dict, with 'dir' added."""
    path = os.path.join(config_module.repo_path(bundle_dir), "policy.yaml")
    with open(path) as f:
        bundle = yaml.safe_load(f)
    bundle["dir"] = os.path.dirname(path)
    return bundle


def _privileged_term(quantity, scales):
    scale = scales.get(quantity)
    return f"{{type: privileged, quantity: {quantity}}}" if scale is None else \
        f"{{type: privileged, quantity: {quantity}, scale: {float(scale)!r}}}"


def privileged_terms_text(cfg):
    scales = cfg["observation"]["privileged_scales"]
    unknown = sorted(set(scales) - set(PRIVILEGED_ORDER))
    if unknown:
        raise ValueError(f"observation.privileged_scales: unknown quantity {unknown} (known: {PRIVILEGED_ORDER})")
    return "\n".join("      - " + _privileged_term(q, scales) for q in PRIVILEGED_ORDER)


def privileged_size(cfg):
    """Values of the privileged vector: two scan grids, base velocity 3, friction 2, mass 1, motors 12."""
    return 2 * len(cfg["env"]["scan_x"]) * len(cfg["env"]["scan_y"]) + 3 + 2 + 1 + 12


def observation_spec(cfg):
    """The teacher's one observation: PROPRIO_TERMS (49 values) then the privileged terms."""
    terms = yaml.safe_load(PROPRIO_TERMS + "\n" + privileged_terms_text(cfg))
    return {"name": "policy", "clip": OBSERVATION_CLIP, "terms": terms}


def check_warm_start_prefix(bundle, spec):
    """The blind walker's observation must be the first terms of the teacher's (its first layer is widened)."""
    walker = bundle["observations"][0]["terms"]
    if spec["terms"][:len(walker)] != walker:
        raise ValueError(f"{bundle['dir']}: its observation terms are not the first terms of PROPRIO_TERMS "
                         "(tools/pipe_student.py); the teacher cannot start from its weights")


def _flow(value):
    """One-line YAML for a policy.yaml value, keys in their order."""
    if isinstance(value, (dict, list)):
        return yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=1000).strip()
    return repr(value) if isinstance(value, float) else str(value)


def write_policy_yaml(path, cfg, base, name, description, model_file):
    description = folded_description(description)
    env = cfg["env"]
    joints = base["joints"]
    joint_lines = ",\n         ".join(", ".join(joints[i:i + 3]) for i in range(0, 12, 3))
    action = {k: v for k, v in base["action"].items() if k != "from"}
    action_lines = "\n".join(f"  {k}: {_flow(v)}" for k, v in action.items())
    with open(path, "w") as f:
        f.write(f"""\
# Written by tools/train/teacher.py export; format: docs/policy-bundles.md, training: docs/training.md.
name: {name}
description: >-
{description}
control_hz: {_flow(base["control_hz"])}

joints: [{joint_lines}]
default_pose: {_flow(base["default_pose"])}   # rad
kp: {_flow(base["kp"])}                        # N*m/rad
kd: {_flow(base["kd"])}                        # N*m*s/rad
command_ranges: {_flow(base["command_ranges"])}

action:
  from: actor.actions
{action_lines}

# Simulation only: the privileged terms come from burrow-sim (height scans on this grid, m).
privileged:
  simulation_only: true
  scan_x: {_flow(env["scan_x"])}
  scan_y: {_flow(env["scan_y"])}
  scan_range: {_flow(env["scan_range"])}

observations:
  - name: policy                # {PROPRIO} proprioception values, then the privileged vector
    clip: {OBSERVATION_CLIP}
    terms:
{PROPRIO_TERMS}
{privileged_terms_text(cfg)}

stages:
  - name: actor
    model: {model_file}
    rate_hz: {_flow(base["control_hz"])}
    inputs: {{obs: observation.policy}}
""")
