"""The teacher's networks: a privileged encoder (privileged vector -> latent, Tanh), the actor MLP
(proprioception + latent -> 12 actions, ELU; the blind walker's shape so it can start from its
weights), a critic MLP on proprioception + the raw privileged vector, and a state-independent
action standard deviation.

Warm start: the blind walker's actor reads the first `inputs` proprioception values (45 for
go2_robot_lab, the first six terms of PROPRIO_TERMS). Its weights are copied; the first layer is
widened to the teacher's input with zero columns for everything the walker did not see (the foot
contacts and the latent), so before any update the teacher's mean action is the walker's.
A teacher exported by tools/train can be the warm start too (encoder and actor copied whole), so a
new run, e.g. in a changed environment, goes on from an old one's policy.
"""

import math

import numpy as np
import onnx
import onnx.numpy_helper
import torch
import torch.nn as nn

from pipe_student import mlp


class Teacher(nn.Module):
    def __init__(self, proprio, privileged, model_cfg):
        super().__init__()
        self.proprio = proprio
        self.privileged = privileged
        latent = model_cfg["latent"]
        self.encoder = nn.Sequential(mlp([privileged] + model_cfg["encoder_hidden"] + [latent]), nn.Tanh())
        self.actor = mlp([proprio + latent] + model_cfg["actor_hidden"] + [12])
        self.critic = mlp([proprio + privileged] + model_cfg["critic_hidden"] + [1])
        self.log_std = nn.Parameter(torch.full((12,), math.log(model_cfg["init_std"])))

    def action_mean(self, obs):
        """obs [B, proprio + privileged] -> mean raw action [B, 12]."""
        proprio, privileged = obs[:, :self.proprio], obs[:, self.proprio:]
        return self.actor(torch.cat([proprio, self.encoder(privileged)], dim=1))

    def value(self, obs):
        return self.critic(obs)[:, 0]

    def distribution(self, obs):
        return torch.distributions.Normal(self.action_mean(obs), self.log_std.exp())


class ActorGraph(nn.Module):
    """What the bundle's ONNX holds: one observation vector in, 12 actions out."""

    def __init__(self, teacher):
        super().__init__()
        self.teacher = teacher

    def forward(self, obs):
        return self.teacher.action_mean(obs)


def read_mlp(weights, prefix):
    """The Linear layers (weight, bias) of an MLP exported from torch: the initializers
    '<prefix>.<k>.weight' and '<prefix>.<k>.bias' of `weights` (name -> array), in order of k."""
    indices = sorted(int(name[len(prefix) + 1:-len(".weight")]) for name in weights
                     if name.startswith(prefix + ".") and name.endswith(".weight")
                     and name[len(prefix) + 1:-len(".weight")].isdigit())
    return [(weights[f"{prefix}.{k}.weight"], weights[f"{prefix}.{k}.bias"]) for k in indices]


def onnx_weights(onnx_path):
    return {t.name: onnx.numpy_helper.to_array(t) for t in onnx.load(onnx_path).graph.initializer}


def _mlp_from(layers, onnx_path, what):
    module = mlp([layers[0][0].shape[1]] + [w.shape[0] for w, _ in layers])
    _copy_mlp(layers, module, onnx_path, what)
    return module


def _copy_mlp(layers, module, onnx_path, what):
    linears = [m for m in module if isinstance(m, nn.Linear)]
    if [tuple(w.shape) for w, _ in layers] != [tuple(m.weight.shape) for m in linears]:
        raise ValueError(f"{onnx_path}: its {what} is {[tuple(w.shape) for w, _ in layers]}, the teacher's "
                         f"{[tuple(m.weight.shape) for m in linears]}")
    with torch.no_grad():
        for (w, b), linear in zip(layers, linears):
            linear.weight.copy_(torch.from_numpy(np.array(w)))
            linear.bias.copy_(torch.from_numpy(np.array(b)))


def warm_start(teacher, onnx_path):
    """Copies a policy into the teacher: a teacher exported by tools/train (encoder and actor, same
    shapes: training goes on from it), or the blind walker's actor into teacher.actor, its first layer
    widened with zero columns. Returns the number of proprioception inputs the source actor read."""
    weights = onnx_weights(onnx_path)
    if read_mlp(weights, "teacher.actor"):
        _copy_mlp(read_mlp(weights, "teacher.encoder.0"), teacher.encoder[0], onnx_path, "encoder")
        _copy_mlp(read_mlp(weights, "teacher.actor"), teacher.actor, onnx_path, "actor")
        return teacher.proprio
    layers = read_mlp(weights, "actor")
    if not layers:
        raise ValueError(f"{onnx_path}: neither a tools/train teacher nor an MLP exported from torch ('actor.N.weight')")
    linears = [m for m in teacher.actor if isinstance(m, nn.Linear)]
    if len(layers) != len(linears):
        raise ValueError(f"{onnx_path}: {len(layers)} layers, the teacher's actor has {len(linears)}")
    inputs = layers[0][0].shape[1]
    with torch.no_grad():
        for k, ((w, b), linear) in enumerate(zip(layers, linears)):
            if k == 0:
                if w.shape[0] != linear.out_features or inputs > teacher.proprio:
                    raise ValueError(f"{onnx_path}: first layer {w.shape} does not fit {tuple(linear.weight.shape)}")
                linear.weight.zero_()
                linear.weight[:, :inputs] = torch.from_numpy(np.array(w))
            else:
                if tuple(w.shape) != tuple(linear.weight.shape):
                    raise ValueError(f"{onnx_path}: layer {k} is {w.shape}, expected {tuple(linear.weight.shape)}")
                linear.weight.copy_(torch.from_numpy(np.array(w)))
            linear.bias.copy_(torch.from_numpy(np.array(b)))
    return inputs


class OnnxPolicy(nn.Module):
    """A bundle's actor rebuilt in torch from its ONNX initializers: a teacher exported by
    tools/train (encoder + actor) or a plain MLP such as the blind walker ('actor.N')."""

    def __init__(self, onnx_path):
        super().__init__()
        weights = onnx_weights(onnx_path)
        if read_mlp(weights, "teacher.actor"):
            self.encoder = nn.Sequential(_mlp_from(read_mlp(weights, "teacher.encoder.0"), onnx_path, "encoder"),
                                         nn.Tanh())
            self.actor = _mlp_from(read_mlp(weights, "teacher.actor"), onnx_path, "actor")
            self.proprio = self.actor[0].in_features - self.encoder[0][-1].out_features
        elif read_mlp(weights, "actor"):
            self.encoder = None
            self.actor = _mlp_from(read_mlp(weights, "actor"), onnx_path, "actor")
            self.proprio = self.actor[0].in_features
        else:
            raise ValueError(f"{onnx_path}: neither a tools/train teacher nor a plain MLP ('actor.N.weight')")

    def forward(self, obs):
        if self.encoder is None:
            return self.actor(obs[:, :self.proprio])
        return self.actor(torch.cat([obs[:, :self.proprio], self.encoder(obs[:, self.proprio:])], dim=1))
