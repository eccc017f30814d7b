#!/usr/bin/python3
"""tools/export_policy.py end to end: writes a verified recurrent policy, refuses an unsupported one.

Usage: test_export_policy.py BURROW_INFER WORK_DIR
"""

import os
import subprocess
import sys

import torch

INFER, WORK = sys.argv[1], sys.argv[2]
EXPORT = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                      "tools", "export_policy.py")
os.makedirs(WORK, exist_ok=True)
failures = []


class RecurrentActor(torch.nn.Module):
    """forward(obs, h) -> (actions, h_new): the explicit-state form the bundle format needs."""

    def __init__(self):
        super().__init__()
        self.gru = torch.nn.GRU(10, 16, batch_first=True)
        self.head = torch.nn.Linear(16, 12)

    def forward(self, obs, h):
        out, h_new = self.gru(obs.unsqueeze(1), h)
        return torch.tanh(self.head(out[:, 0])), h_new


class Unsupported(torch.nn.Module):
    def forward(self, obs):
        return torch.cumsum(obs, dim=1)[:, :12]  # CumSum: not an op burrow's engine runs


def run(module, name, inputs, outputs):
    torch.manual_seed(0)
    ts = os.path.join(WORK, name + ".pt")
    torch.jit.script(module).save(ts)
    out = os.path.join(WORK, name + ".onnx")
    if os.path.exists(out):
        os.remove(out)
    cmd = [sys.executable, EXPORT, "--torchscript", ts, "--out", out, "--infer", INFER]
    for spec in inputs:
        cmd += ["--input", spec]
    for o in outputs:
        cmd += ["--output", o]
    result = subprocess.run(cmd, capture_output=True, text=True)
    return result, out


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message)
    if not condition:
        failures.append(message)


torch.manual_seed(0)
result, out = run(RecurrentActor().eval(), "recurrent", ["obs:1x10", "h:1x1x16"], ["actions", "h_new"])
check(result.returncode == 0, "recurrent actor exports (stderr: %s)" % result.stderr.strip()[-300:])
check(os.path.exists(out), "the verified ONNX file is written")
check("output h_new: [1, 16]" in result.stdout, "the I/O signature names the recurrent output")

result, out = run(Unsupported().eval(), "unsupported", ["obs:1x45"], ["actions"])
check(result.returncode != 0, "a model the engine cannot run is refused")
check(not os.path.exists(out), "and nothing is written")
check("CumSum" in result.stderr, "the refusal names the op (stderr: %s)" % result.stderr.strip()[-300:])

print("%d passed, %d failed" % (6 - len(failures), len(failures)))
sys.exit(1 if failures else 0)
