#!/usr/bin/python3
"""Test fixtures for the policy runtime tests, written into OUT_DIR at test time.

1. Probe graphs (onnx.helper, no torch): small graphs whose output reveals what the runtime fed in.
   - slice_probe.onnx: actions = obs[0:12]; obs has N values (N from the file name's bundle).
   - recurrent_probe.onnx: h_out = h_in + x; actions = h_out (x and h are 12 values).
   - nan_probe.onnx: actions = sqrt(-1 - |obs[0:12]|), always NaN.
   - depth_probe.onnx (a depth stage): pixels = the first 12 values of the 8 x 12 depth image,
     runs = runs_in + 1 with runs_in/runs_out recurrent, so a test sees what ran and how often.
2. robot_lab_sequence.txt: an independent Python re-implementation of the go2_robot_lab bundle's
   documented observation recipe (README of that bundle / rl_sar config) over a sequence of
   pseudo-random robot states, with the bundle's own MLP evaluated in numpy from the ONNX weights,
   so the C++ observation and PD targets can be compared step by step.
"""

import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OUT = sys.argv[1]
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
os.makedirs(OUT, exist_ok=True)


def save(graph, name):
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    onnx.checker.check_model(model)
    onnx.save(model, os.path.join(OUT, name))


def const_i64(name, values):
    return numpy_helper.from_array(np.array(values, dtype=np.int64), name)


def slice_probe(size):
    nodes = [helper.make_node("Slice", ["obs", "starts", "ends", "axes"], ["actions"])]
    graph = helper.make_graph(
        nodes, "slice_probe",
        [helper.make_tensor_value_info("obs", TensorProto.FLOAT, [1, size])],
        [helper.make_tensor_value_info("actions", TensorProto.FLOAT, [1, 12])],
        [const_i64("starts", [0]), const_i64("ends", [12]), const_i64("axes", [1])])
    save(graph, f"slice_probe_{size}.onnx")


def recurrent_probe():
    nodes = [helper.make_node("Add", ["h_in", "x"], ["h_out"]),
             helper.make_node("Identity", ["h_out"], ["actions"])]
    graph = helper.make_graph(
        nodes, "recurrent_probe",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 12]),
         helper.make_tensor_value_info("h_in", TensorProto.FLOAT, [1, 12])],
        [helper.make_tensor_value_info("actions", TensorProto.FLOAT, [1, 12]),
         helper.make_tensor_value_info("h_out", TensorProto.FLOAT, [1, 12])])
    save(graph, "recurrent_probe.onnx")


def nan_probe():
    nodes = [helper.make_node("Slice", ["obs", "starts", "ends", "axes"], ["head"]),
             helper.make_node("Abs", ["head"], ["a"]),
             helper.make_node("Neg", ["a"], ["n"]),
             helper.make_node("Sub", ["n", "one"], ["m"]),
             helper.make_node("Sqrt", ["m"], ["actions"])]
    graph = helper.make_graph(
        nodes, "nan_probe",
        [helper.make_tensor_value_info("obs", TensorProto.FLOAT, [1, 45])],
        [helper.make_tensor_value_info("actions", TensorProto.FLOAT, [1, 12])],
        [const_i64("starts", [0]), const_i64("ends", [12]), const_i64("axes", [1]),
         numpy_helper.from_array(np.array([1.0], dtype=np.float32), "one")])
    save(graph, "nan_probe.onnx")


def robot_lab_sequence(steps=40):
    """The go2_robot_lab recipe, written from its documentation, not from burrow's code."""
    model = onnx.load(os.path.join(REPO, "config/policies/go2_robot_lab/policy.onnx"))
    weights = {t.name: numpy_helper.to_array(t).astype(np.float64) for t in model.graph.initializer}
    gemms = [n for n in model.graph.node if n.op_type == "Gemm"]

    def policy(obs):
        x = obs.astype(np.float64)[None, :]
        for i, node in enumerate(gemms):
            w, b = weights[node.input[1]], weights[node.input[2]]
            trans_b = next((a.i for a in node.attribute if a.name == "transB"), 0)
            x = x @ (w.T if trans_b else w) + b
            if i + 1 < len(gemms):
                x = np.where(x > 0, x, np.expm1(x))  # ELU, alpha 1
        return x[0]

    q0 = np.array([0.0, 0.8, -1.5] * 4)
    scale = np.array([0.125, 0.25, 0.25] * 4)
    rng = np.random.default_rng(7)
    last_action = np.zeros(12)
    lines = [f"{steps}"]
    for _ in range(steps):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(-0.4, 0.4)
        quat = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])  # w, x, y, z
        gyro = rng.normal(0, 1.0, 3)
        q = q0 + rng.normal(0, 0.2, 12)
        dq = rng.normal(0, 3.0, 12)
        cmd = rng.uniform(-1.5, 1.5, 3)  # beyond the +-1 ranges on purpose: the bundle clamps
        w, x, y, z = quat
        rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        gravity = rot.T @ np.array([0.0, 0.0, -1.0])
        obs = np.concatenate([gyro * 0.25, gravity, np.clip(cmd, -1.0, 1.0), q - q0, dq * 0.05, last_action])
        obs = np.clip(obs, -100.0, 100.0).astype(np.float32)
        action = np.clip(policy(obs), -100.0, 100.0)
        target = q0 + scale * action
        last_action = action.astype(np.float32).astype(np.float64)
        for values in (quat, gyro, q, dq, cmd, obs, target):
            lines.append(" ".join(f"{v:.9g}" for v in values))
    with open(os.path.join(OUT, "robot_lab_sequence.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")


def depth_probe():
    nodes = [helper.make_node("Flatten", ["depth"], ["flat"]),
             helper.make_node("Slice", ["flat", "starts", "ends", "axes"], ["pixels"]),
             helper.make_node("Add", ["runs_in", "one"], ["runs_out"]),
             helper.make_node("Identity", ["runs_out"], ["runs"])]
    graph = helper.make_graph(
        nodes, "depth_probe",
        [helper.make_tensor_value_info("depth", TensorProto.FLOAT, [1, 1, 8, 12]),
         helper.make_tensor_value_info("runs_in", TensorProto.FLOAT, [1, 1])],
        [helper.make_tensor_value_info("pixels", TensorProto.FLOAT, [1, 12]),
         helper.make_tensor_value_info("runs", TensorProto.FLOAT, [1, 1]),
         helper.make_tensor_value_info("runs_out", TensorProto.FLOAT, [1, 1])],
        [const_i64("starts", [0]), const_i64("ends", [12]), const_i64("axes", [1]),
         numpy_helper.from_array(np.array([[1.0]], dtype=np.float32), "one")])
    save(graph, "depth_probe.onnx")


depth_probe()
for size in (15, 30, 45, 60, 135):
    slice_probe(size)
recurrent_probe()
nan_probe()
robot_lab_sequence()
print(f"runtime fixtures written to {OUT}")
