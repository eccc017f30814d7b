"""A policy bundle's observation terms and action mapping, computed from the batch environment's
arrays exactly as burrow's PolicyRuntime computes them from a LowState (policy/policy_runtime.cc):
raw values in float64 from the float32 state, rounded to float32, then (raw - offset) * scale and
the clips in float32; the PD target in float64 from the clipped float32 action, rounded to float32
as the LowCmd carries it (docs/sim.md, "One control step").

Only single-frame observations are supported (the teacher has no history); a term the trainer
cannot compute (stage_output, phase) is an error naming it.
"""

import numpy as np

# The Unitree SDK motor order, the order of every joint array of the batch environment
# (docs/robot-model.md, "the three joint orders").
SDK_JOINTS = [leg + "_" + part + "_joint" for leg in ("FR", "FL", "RR", "RL") for part in ("hip", "thigh", "calf")]
SDK_LEGS = ["FR", "FL", "RR", "RL"]  # foot_force order

# Privileged quantities: (size or None for the scan grid, env array, joint-ordered).
PRIVILEGED = {
    "scan_down": (None, "scan_down", False),
    "scan_up": (None, "scan_up", False),
    "base_lin_vel": (3, "base_lin_vel", False),
    "friction": (2, "friction", False),
    "added_mass": (1, "added_mass", False),
    "motor_strength": (12, "motor_strength", True),
}

F32 = np.float32


def projected_gravity(quaternion):
    """Gravity's direction in the body frame, [N, 3] float64, from IMU quaternions w, x, y, z [N, 4]:
    minus the third row of the rotation, PolicyRuntime's formula ((0, 0, -1) upright)."""
    q = np.asarray(quaternion, np.float64)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([-2.0 * (x * z - w * y), -2.0 * (y * z + w * x), -(1.0 - 2.0 * (x * x + y * y))], axis=1)


def per_joint(value, joints, what):
    """A bundle's per-joint value (number, {hip, thigh, calf} or {joint name: value}) in `joints` order."""
    if isinstance(value, (int, float)):
        return np.full(len(joints), float(value))
    if isinstance(value, dict):
        if set(value) == {"hip", "thigh", "calf"}:
            return np.array([float(value[j.split("_")[1]]) for j in joints])
        if set(value) == set(joints):
            return np.array([float(value[j]) for j in joints])
    raise ValueError(f"{what}: expected a number, {{hip, thigh, calf}} or all 12 joint names, got {value!r}")


class ActionMapping:
    """Raw policy action -> PD targets in SDK order, PolicyRuntime's arithmetic (one per world), then
    burrow-controller's safety clamp when `joint_limits` ([12, 2] min/max, rad, SDK order) is given:
    every target inside the limits by `limit_margin` rad (the deploy config's
    safety.joint_limit_margin_rad, controller/control_cycle.cc), so a policy trains on the targets
    the robot will get."""

    def __init__(self, bundle, num_worlds, joint_limits=None, limit_margin=0.0):
        joints = bundle["joints"]
        action = bundle["action"]
        self.sdk_index = np.array([SDK_JOINTS.index(j) for j in joints])  # policy joint k -> SDK slot
        self.default_pose = per_joint(bundle["default_pose"], joints, "default_pose")
        self.scale = per_joint(action["scale"], joints, "action.scale")
        self.clip_max = per_joint(action.get("clip", np.inf), joints, "action.clip")
        self.clip_min = -self.clip_max
        self.alpha = float(action.get("low_pass_alpha", 1.0))
        kp = per_joint(bundle["kp"], joints, "kp")
        kd = per_joint(bundle["kd"], joints, "kd")
        if joint_limits is None:
            self.target_min, self.target_max = np.full(12, -np.inf), np.full(12, np.inf)
        else:
            limits = np.asarray(joint_limits, np.float64)
            self.target_min, self.target_max = limits[:, 0] + limit_margin, limits[:, 1] - limit_margin
        self.kp = np.zeros(12, F32)
        self.kd = np.zeros(12, F32)
        self.kp[self.sdk_index] = kp
        self.kd[self.sdk_index] = kd
        self.last_action = np.zeros((num_worlds, 12), F32)  # clipped raw action, policy order
        self.filtered = np.zeros((num_worlds, 12), F32)

    def reset(self, worlds):
        self.last_action[worlds] = 0.0
        self.filtered[worlds] = 0.0

    def targets(self, raw):
        """raw [N, 12] policy actions -> q_des [N, 12] float32, SDK order; updates last_action."""
        a = np.clip(np.asarray(raw, np.float64), self.clip_min, self.clip_max).astype(F32)
        self.last_action[:] = a
        self.filtered[:] = (self.alpha * a + (1.0 - self.alpha) * self.filtered.astype(np.float64)).astype(F32)
        q = np.empty(a.shape)
        q[:, self.sdk_index] = self.default_pose + self.scale * self.filtered.astype(np.float64)
        return np.clip(q, self.target_min, self.target_max).astype(F32)


def _term_size(term, scan_points):
    kind = term["type"]
    if kind in ("base_ang_vel", "projected_gravity"):
        return 3
    if kind == "imu_roll_pitch":
        return 2
    if kind == "command":
        return len(term.get("components", ["vx", "vy", "wz"]))
    if kind in ("joint_pos", "joint_vel", "last_action"):
        return 12
    if kind == "foot_contact":
        return 4
    if kind == "constant":
        return len(term["values"])
    if kind == "privileged":
        size = PRIVILEGED[term["quantity"]][0]
        return scan_points if size is None else size
    raise ValueError(f"observation term '{kind}' is not supported by tools/train (single-frame terms only)")


def _vector(value, size, default):
    if value is None:
        return np.full(size, default, F32)
    values = np.asarray(value, np.float64).astype(F32)
    return np.full(size, values, F32) if values.ndim == 0 else values


class Observation:
    """One named observation vector of a bundle, built for all worlds at once."""

    def __init__(self, spec, bundle, scan_points):
        if spec.get("history", {}).get("length", 1) != 1:
            raise ValueError(f"observation '{spec['name']}': history is not supported by tools/train")
        joints = bundle["joints"]
        self.name = spec["name"]
        self.clip = F32(spec.get("clip", np.inf))
        self.terms = spec["terms"]
        self.sizes = [_term_size(t, scan_points) for t in self.terms]
        self.size = sum(self.sizes)
        self.offsets = [_vector(t.get("offset"), n, 0.0) for t, n in zip(self.terms, self.sizes)]
        self.scales = [_vector(t.get("scale"), n, 1.0) for t, n in zip(self.terms, self.sizes)]
        self.term_clips = [F32(t.get("clip", np.inf)) for t in self.terms]
        self.sdk_index = np.array([SDK_JOINTS.index(j) for j in joints])
        self.default_pose = per_joint(bundle["default_pose"], joints, "default_pose")
        legs = [joints[3 * k].split("_")[0] for k in range(4)]
        self.foot_index = np.array([SDK_LEGS.index(leg) for leg in legs])
        ranges = bundle.get("command_ranges", {})
        self.command_ranges = [tuple(ranges.get(c, (-1.0, 1.0))) for c in ("vx", "vy", "wz")]

    def privileged_slices(self):
        """(start, stop) of each privileged term, in order."""
        out, start = [], 0
        for term, size in zip(self.terms, self.sizes):
            if term["type"] == "privileged":
                out.append((term["quantity"], start, start + size))
            start += size
        return out

    def _raw(self, term, env, last_action):
        kind = term["type"]
        if kind == "base_ang_vel":
            return env.imu_gyroscope
        if kind == "projected_gravity":
            return projected_gravity(env.imu_quaternion)
        if kind == "imu_roll_pitch":
            return env.imu_rpy[:, :2]
        if kind == "command":
            cmd = env.command.astype(np.float64)
            columns = []
            for c in term.get("components", ["vx", "vy", "wz"]):
                k = ("vx", "vy", "wz").index(c)
                lo, hi = self.command_ranges[k]
                columns.append(np.minimum(hi, np.maximum(lo, cmd[:, k])))
            return np.stack(columns, axis=1)
        if kind == "joint_pos":
            return env.q[:, self.sdk_index].astype(np.float64) - self.default_pose
        if kind == "joint_vel":
            return env.dq[:, self.sdk_index]
        if kind == "last_action":
            return last_action
        if kind == "foot_contact":
            force = env.foot_force[:, self.foot_index].astype(np.float64)
            return (force > float(term["threshold"])).astype(np.float64)
        if kind == "constant":
            return np.broadcast_to(np.asarray(term["values"], np.float64), (env.num_worlds, len(term["values"])))
        # Scan grids flatten [x][y], x-major, as the bundle's privileged block declares them.
        _, array, joint_ordered = PRIVILEGED[term["quantity"]]
        values = getattr(env, array).reshape(env.num_worlds, -1)
        return values[:, self.sdk_index] if joint_ordered else values

    def build(self, env, last_action, out):
        """Writes the [N, size] float32 observation of every world into `out`."""
        start = 0
        for term, size, offset, scale, clip in zip(self.terms, self.sizes, self.offsets, self.scales,
                                                   self.term_clips):
            raw = np.asarray(self._raw(term, env, last_action)).astype(F32)
            value = (raw - offset) * scale
            value = np.minimum(clip, np.maximum(-clip, value))
            out[:, start:start + size] = np.minimum(self.clip, np.maximum(-self.clip, value))
            start += size
        return out
