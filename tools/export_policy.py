#!/usr/bin/python3
"""Export a PyTorch policy to ONNX for a burrow policy bundle, and verify it before writing.

Input is a TorchScript file (torch.jit.save, as Isaac Lab / rsl_rl / legged_gym exporters write),
or a state_dict plus the Python factory that builds its module. Output is an ONNX graph at opset 17
with batch 1 and static shapes. Recurrent state must be explicit: the module's forward takes the
hidden state as an input and returns the new one as an output (GRU/LSTM hidden in/out); name both
with --input / --output and declare them as a `recurrent` pair in policy.yaml.

Verification: the exported graph is run through burrow's own engine (burrow-infer run) on random
and realistic inputs and compared with torch; a model that disagrees beyond the tolerance is not
written (atol + rtol * |torch|, 1e-5 each by default). Finally the I/O signature is printed, ready to paste into policy.yaml.

Examples:
  tools/export_policy.py --torchscript policy.pt --input obs:1x45 --output actions \
      --out config/policies/my_policy/policy.onnx
  tools/export_policy.py --state-dict ckpt.pt --factory my_arch.py:make_actor \
      --input obs:1x45 --input h_in:1x1x512 --output actions --output h_out --out actor.onnx
"""

import argparse
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import torch

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_tensor_arg(text):
    """'name:1x45' -> ('name', [1, 45])."""
    if ":" not in text:
        raise argparse.ArgumentTypeError(f"expected NAME:SHAPE like obs:1x45, got '{text}'")
    name, shape = text.split(":", 1)
    try:
        dims = [int(d) for d in shape.lower().split("x")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"bad shape '{shape}' in '{text}' (use e.g. 1x45)")
    if not name or any(d <= 0 for d in dims):
        raise argparse.ArgumentTypeError(f"bad tensor spec '{text}'")
    return name, dims


def load_module(args):
    if args.torchscript:
        return torch.jit.load(args.torchscript, map_location="cpu")
    path, _, factory = args.factory.partition(":")
    if not factory:
        sys.exit(f"export_policy: --factory must be FILE.py:FUNCTION, got '{args.factory}'")
    spec = importlib.util.spec_from_file_location("policy_factory", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    module = getattr(mod, factory)()
    state = torch.load(args.state_dict, map_location="cpu")
    if isinstance(state, dict) and args.state_dict_key:
        state = state[args.state_dict_key]
    module.load_state_dict(state)
    return module


def as_tuple(value):
    return value if isinstance(value, (tuple, list)) else (value,)


def sample_inputs(inputs, rng, realistic):
    """Random inputs; 'realistic' ones are small (observations are scaled to about [-1, 1]) with an
    upright projected gravity where the first input looks like a 45/48-value proprio vector."""
    tensors = []
    for index, (_, shape) in enumerate(inputs):
        if realistic:
            x = rng.normal(0.0, 0.3, size=shape).astype(np.float32)
            if index == 0 and shape[-1] >= 6:
                x[..., 3:6] = (0.0, 0.0, -1.0)
        else:
            x = rng.uniform(-2.0, 2.0, size=shape).astype(np.float32)
        tensors.append(x)
    return tensors


def run_engine(infer, model, input_names, output_names, cases):
    with tempfile.TemporaryDirectory() as tmp:
        inp = os.path.join(tmp, "in.json")
        out = os.path.join(tmp, "out.json")
        with open(inp, "w") as f:
            json.dump({"cases": [{"inputs": {n: {"shape": list(x.shape), "data": x.ravel().tolist()}
                                             for n, x in zip(input_names, case)}} for case in cases]}, f)
        result = subprocess.run([infer, "run", "--model", model, "--inputs", inp, "--outputs", out],
                                capture_output=True, text=True)
        if result.returncode != 0:
            sys.exit(f"export_policy: burrow's engine rejected the exported model:\n{result.stderr.strip()}")
        with open(out) as f:
            data = json.load(f)
    return [[np.array(c["outputs"][n]["data"], dtype=np.float32) for n in output_names] for c in data["cases"]]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--torchscript", help="TorchScript policy file")
    source.add_argument("--state-dict", help="state_dict file (needs --factory)")
    parser.add_argument("--factory", help="FILE.py:FUNCTION returning the nn.Module for --state-dict")
    parser.add_argument("--state-dict-key", help="key of the state_dict inside a checkpoint dict")
    parser.add_argument("--input", action="append", type=parse_tensor_arg, required=True,
                        help="graph input NAME:SHAPE, in forward() argument order (repeat)")
    parser.add_argument("--output", action="append", required=True,
                        help="graph output name, in forward() return order (repeat)")
    parser.add_argument("--out", required=True, help="ONNX file to write")
    parser.add_argument("--opset", type=int, default=17)
    parser.add_argument("--atol", type=float, default=1e-5, help="absolute tolerance of |engine - torch|")
    parser.add_argument("--rtol", type=float, default=1e-5, help="relative tolerance of |engine - torch|")
    parser.add_argument("--cases", type=int, default=8, help="random and realistic cases each")
    parser.add_argument("--infer", default=os.path.join(REPO, "build", "bin", "burrow-infer"),
                        help="burrow-infer binary used to verify the export")
    args = parser.parse_args()
    if args.state_dict and not args.factory:
        parser.error("--state-dict needs --factory")
    if not os.access(args.infer, os.X_OK):
        sys.exit(f"export_policy: {args.infer} not found; build burrow first (scripts/setup.sh)")

    module = load_module(args)
    module.eval()
    input_names = [n for n, _ in args.input]
    rng = np.random.default_rng(0)
    example = [torch.from_numpy(x) for x in sample_inputs(args.input, rng, realistic=True)]

    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        candidate = os.path.join(tmp, "candidate.onnx")
        torch.onnx.export(module, tuple(example), candidate, opset_version=args.opset, input_names=input_names,
                          output_names=args.output, do_constant_folding=True)

        cases = [sample_inputs(args.input, rng, realistic=(i % 2 == 0)) for i in range(2 * args.cases)]
        with torch.no_grad():
            expected = [[t.numpy().ravel() for t in as_tuple(module(*[torch.from_numpy(x) for x in case]))]
                        for case in cases]
        got = run_engine(args.infer, candidate, input_names, args.output, cases)
        worst = 0.0  # max |engine - torch| / (atol + rtol |torch|): at most 1 passes
        worst_abs = 0.0
        for exp_case, got_case in zip(expected, got):
            for name, e, g in zip(args.output, exp_case, got_case):
                if e.shape != g.shape:
                    sys.exit(f"export_policy: output '{name}' has {g.size} values in ONNX, {e.size} in torch")
                if e.size:
                    diff = np.abs(e - g)
                    worst = max(worst, float(np.max(diff / (args.atol + args.rtol * np.abs(e)))))
                    worst_abs = max(worst_abs, float(np.max(diff)))
        if worst > 1.0:
            sys.exit(f"export_policy: ONNX disagrees with torch (max |diff| {worst_abs:.3g}, beyond "
                     f"atol {args.atol:g} + rtol {args.rtol:g} x |torch|); not written")
        shutil.copyfile(candidate, args.out)

    print(f"wrote {args.out} (opset {args.opset}); verified on {len(cases)} cases, "
          f"max |engine - torch| = {worst_abs:.3g}")
    print("I/O signature for policy.yaml:")
    for name, shape in args.input:
        print(f"  input  {name}: {shape}")
    for name, value in zip(args.output, expected[0]):
        print(f"  output {name}: [1, {value.size}]")


if __name__ == "__main__":
    main()
