#!/usr/bin/python3
"""Builds the engine's golden test models with PyTorch and records reference outputs.

Usage: make_golden_models.py OUT_DIR [--rl-sar DIR]

Writes OUT_DIR/<case>.onnx and OUT_DIR/manifest.json:
  {"cases": [{"name", "model", "opset", "inputs": {name: {"shape", "data"}}, "outputs": {...},
              "outputs_bf16": {...}}]}
Weights are random with fixed seeds; the ONNX files are float32 while the references come from
the same module run in float64, so the comparison measures the engine's error alone.
"outputs_bf16" is the same float64 run with the weights the engine stores as bfloat16 when asked
to (WeightPrecision::kBfloat16: every Linear weight, GRU/LSTM input and recurrent matrices) rounded
to bfloat16 first, so that an engine loaded with bf16 weights can be checked to the float32
tolerance too.
The network families are also saved as traced TorchScript (OUT_DIR/family_*.pt) for the benchmarks.
The rl_sar TorchScript policies, when present, are exported to OUT_DIR/rl_sar_<name>.onnx.
"""

import argparse
import json
import os
import sys
import warnings

import numpy as np
import onnx
import torch
import torch.nn as nn
import torch.nn.functional as F
from onnx import TensorProto, helper, numpy_helper

warnings.filterwarnings("ignore")


class Lambda(nn.Module):
    def __init__(self, fn, *modules):
        super().__init__()
        self.fn = fn
        self.mods = nn.ModuleList(modules)

    def forward(self, *xs):
        return self.fn(self.mods, *xs)


def randomize(module, seed):
    """Non-zero biases and BatchNorm statistics (fixed seed); weights keep PyTorch's seeded init."""
    g = torch.Generator().manual_seed(seed)
    for p in module.parameters():
        if p.dim() == 1:
            with torch.no_grad():
                p.copy_(torch.rand(p.shape, generator=g) * 0.6 - 0.3)
    for m in module.modules():
        if isinstance(m, nn.BatchNorm2d) or isinstance(m, nn.BatchNorm1d):
            with torch.no_grad():
                m.running_mean.copy_(torch.rand(m.running_mean.shape, generator=g) - 0.5)
                m.running_var.copy_(torch.rand(m.running_var.shape, generator=g) + 0.5)
                m.weight.copy_(torch.rand(m.weight.shape, generator=g) + 0.5)
    return module


def bf16_round(a):
    """float32 -> bfloat16 -> float32, round to nearest even (the engine's RoundToBf16; the weights
    here are finite)."""
    bits = np.ascontiguousarray(a, dtype=np.float32).view(np.uint32).astype(np.uint64)
    bits = (bits + 0x7FFF + ((bits >> 16) & 1)) & 0xFFFF0000
    return bits.astype(np.uint32).view(np.float32)


def round_gemv_weights(module):
    """Rounds to bfloat16, in place, the weights the engine stores as bf16 with
    WeightPrecision::kBfloat16: nn.Linear weights (Gemm / MatMul with a constant B) and the GRU /
    LSTM input and recurrent matrices. Biases, convolutions and normalisations stay as they are."""
    with torch.no_grad():
        for m in module.modules():
            if isinstance(m, nn.Linear):
                params = [m.weight]
            elif isinstance(m, (nn.GRU, nn.LSTM)):
                params = [p for n, p in m.named_parameters() if n.startswith("weight_")]
            else:
                continue
            for p in params:
                rounded = torch.from_numpy(bf16_round(p.detach().float().numpy()))
                # PyTorch's own float -> bfloat16 conversion rounds to nearest even as well.
                assert torch.equal(rounded, p.detach().float().to(torch.bfloat16).float())
                p.copy_(rounded.to(p.dtype))


def flatten_outputs(outs):
    if isinstance(outs, torch.Tensor):
        outs = (outs,)
    flat = []
    for o in outs:
        if isinstance(o, (tuple, list)):
            flat.extend(o)
        else:
            flat.append(o)
    return flat


def tensor_json(t):
    a = np.asarray(t, dtype=np.float64)
    return {"shape": list(a.shape), "data": [float(np.float32(x)) for x in a.reshape(-1)]}


class Writer:
    def __init__(self, out_dir):
        self.out_dir = out_dir
        self.cases = []

    def torch_case(self, name, module, inputs, input_names, output_names, opset=13, seed=0, torchscript=False):
        module = randomize(module, seed).eval()
        path = os.path.join(self.out_dir, name + ".onnx")
        with torch.no_grad():
            torch.onnx.export(module, tuple(inputs), path, opset_version=opset,
                              input_names=input_names, output_names=output_names,
                              do_constant_folding=True)
            if torchscript:  # for bench/engine_bench's libtorch column
                torch.jit.trace(module, tuple(inputs)).save(os.path.join(self.out_dir, name + ".pt"))
            # Inputs as float32 values, evaluated in float64.
            ins64 = [x.float().double() for x in inputs]
            outs = flatten_outputs(module.double()(*ins64))
            round_gemv_weights(module)
            outs_bf16 = flatten_outputs(module(*ins64))
        self.add(name, opset, dict(zip(input_names, ins64)), dict(zip(output_names, outs)),
                 dict(zip(output_names, outs_bf16)))

    def add(self, name, opset, inputs, outputs, outputs_bf16):
        def tensors(d):
            return {k: tensor_json(v.detach().numpy() if isinstance(v, torch.Tensor) else v) for k, v in d.items()}
        self.cases.append({
            "name": name,
            "model": name + ".onnx",
            "opset": opset,
            "inputs": tensors(inputs),
            "outputs": tensors(outputs),
            "outputs_bf16": tensors(outputs_bf16),
        })

    def finish(self):
        with open(os.path.join(self.out_dir, "manifest.json"), "w") as f:
            json.dump({"cases": self.cases}, f)


def r(*shape, seed=1, scale=1.0):
    g = torch.Generator().manual_seed(seed)
    return (torch.rand(shape, generator=g) * 2 - 1) * scale


def op_cases(w):
    # Also the benchmarks' measure of a runtime's per-call overhead.
    w.torch_case("trivial_add", Lambda(lambda m, x: x + 1.0), [r(1, 1)], ["x"], ["y"])
    w.torch_case("gemm_odd", nn.Linear(13, 7), [r(1, 13)], ["x"], ["y"], opset=11)
    w.torch_case("gemm_rows", nn.Linear(9, 5), [r(3, 9)], ["x"], ["y"])
    w.torch_case("matmul_add_3d", nn.Linear(5, 6), [r(1, 3, 5)], ["x"], ["y"], opset=17)
    w.torch_case("matmul_runtime", Lambda(lambda m, a, b: torch.matmul(a, b)),
                 [r(2, 3, 4), r(1, 4, 5, seed=2)], ["a", "b"], ["y"])
    w.torch_case("binary_broadcast",
                 Lambda(lambda m, a, b: (a + b) * (a - b) / (b * b + 1.0) - a * 0.5 + b.neg()),
                 [r(1, 3, 1, 5), r(4, 1, seed=3)], ["a", "b"], ["y"])
    w.torch_case("pow_scalar", Lambda(lambda m, x: x.pow(2) + (x.abs() + 0.1).pow(3.0) + x.abs().pow(0.5)),
                 [r(2, 7)], ["x"], ["y"])
    w.torch_case("activations",
                 Lambda(lambda m, x: torch.cat([
                     F.relu(x), F.leaky_relu(x, 0.2), F.elu(x, 0.7), F.selu(x), torch.tanh(x),
                     torch.sigmoid(x), F.softplus(x), torch.clamp(x, -0.5, 0.7), torch.exp(x),
                     torch.sqrt(x.abs() + 0.1)], dim=1)),
                 [r(1, 11, scale=3.0)], ["x"], ["y"])
    w.torch_case("clip_opset11", Lambda(lambda m, x: torch.clamp(x, min=-0.3)), [r(1, 6)], ["x"], ["y"], opset=11)
    w.torch_case("conv2d_awkward", nn.Conv2d(3, 8, (3, 5), stride=(2, 1), padding=(1, 2), dilation=(1, 2)),
                 [r(1, 3, 11, 13)], ["x"], ["y"])
    w.torch_case("conv2d_groups", nn.Conv2d(4, 6, 3, stride=2, groups=2), [r(1, 4, 9, 8)], ["x"], ["y"])
    w.torch_case("conv2d_depthwise_relu", nn.Sequential(nn.Conv2d(5, 5, 3, padding=1, groups=5), nn.ReLU()),
                 [r(1, 5, 7, 6)], ["x"], ["y"])
    w.torch_case("conv2d_pointwise", nn.Conv2d(6, 3, 1), [r(1, 6, 4, 5)], ["x"], ["y"])
    w.torch_case("conv1d_stride", nn.Conv1d(5, 7, 3, stride=2, padding=1), [r(1, 5, 17)], ["x"], ["y"], opset=11)
    w.torch_case("conv_batchnorm_elu", nn.Sequential(nn.Conv2d(3, 4, 3), nn.BatchNorm2d(4), nn.ELU()),
                 [r(1, 3, 8, 9)], ["x"], ["y"])
    w.torch_case("batchnorm_alone", Lambda(lambda m, x: m[0](x * 2.0), nn.BatchNorm2d(3)),
                 [r(1, 3, 4, 5)], ["x"], ["y"])
    w.torch_case("maxpool2d_pad", nn.MaxPool2d(3, stride=2, padding=1), [r(1, 2, 9, 10)], ["x"], ["y"])
    w.torch_case("maxpool2d_ceil", nn.MaxPool2d(2, stride=2, ceil_mode=True), [r(1, 2, 7, 9)], ["x"], ["y"])
    w.torch_case("avgpool2d_include_pad", nn.AvgPool2d(3, stride=2, padding=1), [r(1, 2, 7, 8)], ["x"], ["y"])
    w.torch_case("avgpool2d_exclude_pad", nn.AvgPool2d(3, stride=2, padding=1, count_include_pad=False),
                 [r(1, 2, 7, 8)], ["x"], ["y"])
    w.torch_case("pool1d", Lambda(lambda m, x: torch.cat([m[0](x), m[1](x)], dim=2),
                                  nn.MaxPool1d(3, stride=2), nn.AvgPool1d(3, stride=2)),
                 [r(1, 4, 11)], ["x"], ["y"])
    w.torch_case("global_average_pool", nn.AdaptiveAvgPool2d(1), [r(1, 5, 6, 7)], ["x"], ["y"])
    w.torch_case("shape_arithmetic", Lambda(lambda m, x: x.view(x.size(0), -1) * 2.0 + x.flatten(1)),
                 [r(1, 3, 4, 5)], ["x"], ["y"])
    w.torch_case("squeeze_unsqueeze_opset11",
                 Lambda(lambda m, x: x.unsqueeze(0).squeeze(1).transpose(0, 2).squeeze(-1).unsqueeze(-1)),
                 [r(1, 1, 5, 1)], ["x"], ["y"], opset=11)
    w.torch_case("squeeze_unsqueeze_opset13",
                 Lambda(lambda m, x: x.unsqueeze(0).squeeze(1).transpose(0, 2).squeeze(-1).unsqueeze(-1)),
                 [r(1, 1, 5, 1)], ["x"], ["y"], opset=13)
    w.torch_case("transpose_permute", Lambda(lambda m, x: x.permute(0, 3, 1, 2).contiguous() + 1.0),
                 [r(1, 3, 4, 5)], ["x"], ["y"])
    w.torch_case("concat_split",
                 Lambda(lambda m, a, b: torch.cat(list(torch.split(torch.cat([a, b], dim=2), [2, 5, 1], dim=2))[::-1], dim=2)),
                 [r(1, 2, 3), r(1, 2, 5, seed=4)], ["a", "b"], ["y"])
    w.torch_case("chunk_opset17", Lambda(lambda m, x: torch.cat(torch.chunk(x, 3, dim=1)[1:], dim=0)),
                 [r(1, 9)], ["x"], ["y"], opset=17)
    w.torch_case("slice_variants",
                 Lambda(lambda m, x: torch.cat([x[:, 1:].flatten(1), x[:, ::2].flatten(1), x[..., -3:].flatten(1),
                                                x[:, 2:7:3].flatten(1)], dim=1)),
                 [r(1, 8, 4)], ["x"], ["y"])
    w.torch_case("gather_index", Lambda(lambda m, x: x[:, 2] + x[:, -1] + x[0, 1:4, 1]),
                 [r(1, 5, 3)], ["x"], ["y"])
    w.torch_case("expand", Lambda(lambda m, x: x.expand(2, 3, 4) * 1.5), [r(1, 3, 1)], ["x"], ["y"])
    w.torch_case("reductions",
                 Lambda(lambda m, x: torch.cat([x.mean(dim=1), x.sum(dim=1), x.amax(dim=1), x.norm(dim=1)], dim=1)),
                 [r(1, 6, 5)], ["x"], ["y"])
    w.torch_case("reduce_keepdims_opset11", Lambda(lambda m, x: x.mean(dim=(1, 2), keepdim=True) + x.sum(dim=-1, keepdim=True)),
                 [r(1, 3, 4)], ["x"], ["y"], opset=11)
    w.torch_case("normalize", Lambda(lambda m, x: F.normalize(x, p=2.0, dim=-1)), [r(1, 16)], ["x"], ["y"])
    w.torch_case("softmax_last", Lambda(lambda m, x: F.softmax(x, dim=-1)), [r(2, 3, 7, scale=4.0)], ["x"], ["y"])
    w.torch_case("softmax_axis1_opset11", Lambda(lambda m, x: F.softmax(x, dim=1)), [r(1, 6, scale=4.0)], ["x"], ["y"], opset=11)
    w.torch_case("gru_multistep", nn.GRU(7, 11), [r(5, 1, 7), r(1, 1, 11, seed=5)], ["x", "h0"], ["y", "hn"])
    w.torch_case("lstm_multistep", Lambda(lambda m, x, h, c: m[0](x, (h, c)), nn.LSTM(6, 9)),
                 [r(4, 1, 6), r(1, 1, 9, seed=6), r(1, 1, 9, seed=7)],
                 ["x", "h0", "c0"], ["y", "hn", "cn"])
    gru_reset_before(w)


def gru_reset_before(w):
    """ONNX GRU with linear_before_reset=0 (PyTorch always exports 1), reference in numpy float64."""
    seq, inp, hid = 3, 4, 5
    rng = np.random.default_rng(11)
    W = rng.uniform(-0.5, 0.5, (1, 3 * hid, inp)).astype(np.float32)
    R = rng.uniform(-0.5, 0.5, (1, 3 * hid, hid)).astype(np.float32)
    B = rng.uniform(-0.5, 0.5, (1, 6 * hid)).astype(np.float32)
    x = rng.uniform(-1, 1, (seq, 1, inp)).astype(np.float32)
    h0 = rng.uniform(-1, 1, (1, 1, hid)).astype(np.float32)
    node = helper.make_node("GRU", ["x", "W", "R", "B", "", "h0"], ["y", "hn"], hidden_size=hid,
                            linear_before_reset=0)
    graph = helper.make_graph(
        [node], "gru_reset_before",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, [seq, 1, inp]),
         helper.make_tensor_value_info("h0", TensorProto.FLOAT, [1, 1, hid])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, [seq, 1, 1, hid]),
         helper.make_tensor_value_info("hn", TensorProto.FLOAT, [1, 1, hid])],
        [numpy_helper.from_array(W, "W"), numpy_helper.from_array(R, "R"), numpy_helper.from_array(B, "B")])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 14)])
    onnx.save(model, os.path.join(w.out_dir, "gru_reset_before.onnx"))

    def sig(v):
        return 1.0 / (1.0 + np.exp(-v))

    def run(W, R):
        Wd, Rd, Bd = W[0].astype(np.float64), R[0].astype(np.float64), B[0].astype(np.float64)
        h = h0[0, 0].astype(np.float64)
        ys = []
        for t in range(seq):
            xt = x[t, 0].astype(np.float64)
            gx = Wd @ xt + Bd[:3 * hid]
            z = sig(gx[:hid] + Rd[:hid] @ h + Bd[3 * hid:4 * hid])
            rr = sig(gx[hid:2 * hid] + Rd[hid:2 * hid] @ h + Bd[4 * hid:5 * hid])
            cand = np.tanh(gx[2 * hid:] + Rd[2 * hid:] @ (rr * h) + Bd[5 * hid:])
            h = (1 - z) * cand + z * h
            ys.append(h.copy())
        return {"y": np.array(ys).reshape(seq, 1, 1, hid), "hn": h.reshape(1, 1, hid)}
    w.add("gru_reset_before", 14, {"x": x, "h0": h0}, run(W, R), run(bf16_round(W), bf16_round(R)))


# The network families are burrow's pipe student's (tools/pipe_student.py) at the sizes below.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools"))
from pipe_student import DepthEncoder, HistoryActor, RecurrentHead, mlp  # noqa: E402


def family_cases(w):
    w.torch_case("family_a_blind_mlp", mlp([45, 512, 256, 128, 12]), [r(1, 45)], ["obs"], ["actions"], opset=14, seed=21, torchscript=True)
    w.torch_case("family_b_history_mlp", nn.Sequential(nn.Flatten(), mlp([6 * 45, 512, 256, 128, 12])),
                 [r(1, 6, 45)], ["obs_history"], ["actions"], opset=13, seed=22, torchscript=True)
    w.torch_case("family_c_depth_encoder", DepthEncoder(), [r(1, 1, 58, 87)], ["depth"], ["latent"], opset=13, seed=23, torchscript=True)
    w.torch_case("family_d_recurrent_head", RecurrentHead(), [r(1, 32), r(1, 53, seed=8), r(1, 1, 512, seed=9)],
                 ["latent", "proprio", "h0"], ["actions", "hn"], opset=14, seed=24, torchscript=True)
    w.torch_case("family_e_history_actor", HistoryActor(), [r(1, 10, 45)], ["history"], ["actions"], opset=17, seed=25, torchscript=True)


def kernel_path_cases(w):
    """The engine's kernel variants (docs/engine.md "Kernels"): a GEMV tail group with a fused
    activation, a convolution by positions with partly padded windows and BatchNormalization folded
    into its packed weights, a direct convolution with dilation and a padded channel quad, and
    max pooling with its activation fused. After the families, so that their weights stay put."""
    w.torch_case("gemm_tail_elu", nn.Sequential(nn.Linear(20, 70), nn.ELU()), [r(1, 20)], ["x"], ["y"])
    w.torch_case("conv2d_positions_padded_bn",
                 nn.Sequential(nn.Conv2d(3, 8, (2, 3), padding=(0, 1), dilation=(1, 2)), nn.BatchNorm2d(8), nn.ELU()),
                 [r(1, 3, 3, 6)], ["x"], ["y"])
    w.torch_case("conv2d_direct_dilated_bn",
                 nn.Sequential(nn.Conv2d(3, 5, 3, dilation=2), nn.BatchNorm2d(5), nn.Tanh()),
                 [r(1, 3, 9, 11)], ["x"], ["y"])
    w.torch_case("maxpool2d_inside_relu", nn.Sequential(nn.MaxPool2d(3, stride=2), nn.ReLU()),
                 [r(1, 3, 11, 13)], ["x"], ["y"])


def export_rl_sar(out_dir, rl_sar_dir):
    for name, rel, shape in [("robot_lab", "policy/go2/robot_lab/policy.pt", (1, 45)),
                             ("himloco", "policy/go2/himloco/himloco.pt", (1, 270))]:
        path = os.path.join(rl_sar_dir, rel)
        if not os.path.exists(path):
            print(f"rl_sar policy {path} absent, not exported")
            continue
        module = torch.jit.load(path, map_location="cpu").eval()
        torch.onnx.export(module, (torch.zeros(shape),), os.path.join(out_dir, f"rl_sar_{name}.onnx"),
                          opset_version=13, input_names=["obs"], output_names=["actions"])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out_dir")
    default_rl_sar = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "..", "shared",
                                  "reference", "pretrained_policies", "rl_sar")
    parser.add_argument("--rl-sar", default=default_rl_sar, help="folder of the rl_sar pretrained policies "
                        "(default: the shared reference folder beside the repository; skipped when absent)")
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    torch.set_num_threads(1)
    torch.manual_seed(0)  # module weights are initialised in construction order from here
    w = Writer(args.out_dir)
    op_cases(w)
    family_cases(w)
    kernel_path_cases(w)
    w.finish()
    if os.path.isdir(args.rl_sar):
        export_rl_sar(args.out_dir, args.rl_sar)
    else:
        print(f"rl_sar policies not found at {args.rl_sar}; their golden tests will skip")
    print(f"wrote {len(w.cases)} golden cases to {args.out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
