#!/usr/bin/python3
"""burrow's depth student for pipes: the network family of the seed paper's stage two, and its export
as a policy bundle.

The student has three parts, split where burrow runs them (docs/depth.md):
  encoder  58 x 87 preprocessed depth image -> depth latent (32); runs on the depth thread for each
           camera frame at 10 Hz. Convolutional, as Extreme Parkour's DepthOnlyFCBackbone58x87:
           Conv 5x5 (32) - MaxPool 2 - ELU - Conv 3x3 (64) - ELU - Linear 128 - ELU - Linear 32.
  head     depth latent + proprioception -> depth output (32 latent + 2 yaw, tanh) with a GRU (512)
           whose state the runtime carries; runs in the control loop at 10 Hz, reading the newest
           latent the depth thread published.
  actor    proprioception history (10 frames, oldest first) + depth output -> 12 joint actions; 50 Hz.
           A 1-D convolutional history encoder feeding an MLP 512-256-128 (ELU).
Sizes follow /work/shared/reference/notes/policy_conventions.md §1 (Extreme Parkour, facts cited
there). The proprioception frame is the blind walker's 45 values plus 4 foot contacts.

Usage:
  tools/pipe_student.py reference OUT_DIR   writes an untrained (seeded random) bundle: the plumbing
                                            and benchmark reference, not a policy that walks.
Python API (for tools/train): Student(), write_bundle(student, out_dir, name, description).
"""

import argparse
import os
import sys
import textwrap
import warnings

import torch
import torch.nn as nn

PROPRIO = 49          # 3 + 3 + 3 + 12 + 12 + 12 + 4, see PROPRIO_TERMS
HISTORY = 10          # actor's proprioception frames
LATENT = 32           # depth latent
DEPTH_OUT = LATENT + 2  # latent + yaw
HIDDEN = 512          # GRU state
IMAGE = (58, 87)      # rows, columns of the preprocessed depth image

# The observation terms of one proprioception frame, as policy.yaml declares them.
PROPRIO_TERMS = """\
      - {type: base_ang_vel, scale: 0.25}        # rad/s
      - {type: projected_gravity}
      - {type: command}                          # vx, vy, wz
      - {type: joint_pos}                        # q - default_pose, rad
      - {type: joint_vel, scale: 0.05}           # rad/s
      - {type: last_action}
      - {type: foot_contact, threshold: 20.0}   # foot force sensor units"""

# The depth spec the student is trained with (docs/depth.md): burrow-sim's and the robot's D435
# 16:9 mode 424 x 240 (87 deg HFOV), a thin border cropped as in Extreme Parkour, area resampling,
# holes filled with the farthest neighbour, [0, 2] m -> [-0.5, 0.5], one frame of delay.
DEPTH_SPEC = """\
depth:
  camera: {width: 424, height: 240, horizontal_fov_deg: 87.0}
  crop: {top: 0, bottom: 8, left: 16, right: 16}
  size: {height: 58, width: 87}
  interpolation: area
  invalid_fill: farthest_neighbour
  clip_m: [0.0, 2.0]
  output_range: [-0.5, 0.5]
  delay_frames: 1"""


def mlp(sizes, act=nn.ELU):
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(act())
    return nn.Sequential(*layers)


class DepthEncoder(nn.Module):
    def __init__(self, latent=LATENT):
        super().__init__()
        self.conv = nn.Sequential(nn.Conv2d(1, 32, 5), nn.MaxPool2d(2), nn.ELU(), nn.Conv2d(32, 64, 3), nn.ELU(),
                                  nn.Flatten(), nn.Linear(64 * 25 * 39, 128), nn.ELU(), nn.Linear(128, latent))

    def forward(self, depth):  # [B, 1, 58, 87]
        return self.conv(depth)


class RecurrentHead(nn.Module):
    def __init__(self, latent=LATENT, proprio=53, hidden=HIDDEN, out=DEPTH_OUT):
        super().__init__()
        self.pre = nn.Sequential(nn.Linear(latent + proprio, 128), nn.ELU(), nn.Linear(128, 32))
        self.gru = nn.GRU(32, hidden)
        self.out = nn.Linear(hidden, out)

    def forward(self, latent, proprio, h0):  # h0: [1, B, hidden]
        x = self.pre(torch.cat([latent, proprio], dim=1))
        y, hn = self.gru(x.unsqueeze(0), h0)
        return torch.tanh(self.out(y[0])), hn


class HistoryActor(nn.Module):
    def __init__(self, frame=45, extra=0):
        super().__init__()
        self.encoder = nn.Sequential(nn.Conv1d(frame, 32, 4, stride=2), nn.ELU(), nn.Conv1d(32, 16, 2), nn.ELU(),
                                     nn.Flatten())
        self.actor = mlp([frame + 16 * 3 + extra, 512, 256, 128, 12])
        self.extra = extra

    def forward(self, history, *extra):  # history: [B, 10, frame], oldest first
        latent = self.encoder(history.transpose(1, 2))
        # The newest frame by slicing (not indexing), which OpenCV dnn can import for the benchmark.
        return self.actor(torch.cat([history[:, -1:].flatten(1), latent, *extra], dim=1))


class Student(nn.Module):
    """The three parts together, for training; write_bundle exports them separately."""

    def __init__(self):
        super().__init__()
        self.encoder = DepthEncoder()
        self.head = RecurrentHead(proprio=PROPRIO)
        self.actor = HistoryActor(frame=PROPRIO, extra=DEPTH_OUT)


def _export(module, args, path, input_names, output_names):
    torch.onnx.export(module, args, path, opset_version=14, input_names=input_names, output_names=output_names)


def folded_description(text):
    """`text` as the indented lines of a policy.yaml `description: >-` block. Lines break at spaces
    only: YAML folds each line break back into a space, so a break after a hyphen (a path such as
    /work/ci-clone) would come back as "ci- clone"."""
    return "\n".join("  " + line for line in textwrap.wrap(text, 96, break_on_hyphens=False,
                                                           break_long_words=False))


def write_bundle(student, out_dir, name, description, depth_spec=DEPTH_SPEC):
    """Writes OUT_DIR/{encoder,head,actor}.onnx and policy.yaml for `student` (a Student). `depth_spec`
    (the `depth:` block) is DEPTH_SPEC but for tools/train's lower-resolution training camera."""
    os.makedirs(out_dir, exist_ok=True)
    student = student.eval()
    with torch.no_grad():
        _export(student.encoder, (torch.zeros(1, 1, *IMAGE),), os.path.join(out_dir, "encoder.onnx"),
                ["depth"], ["latent"])
        _export(student.head, (torch.zeros(1, LATENT), torch.zeros(1, PROPRIO), torch.zeros(1, 1, HIDDEN)),
                os.path.join(out_dir, "head.onnx"), ["latent", "proprio", "h_in"], ["depth_out", "h_out"])
        _export(student.actor, (torch.zeros(1, HISTORY, PROPRIO), torch.zeros(1, DEPTH_OUT)),
                os.path.join(out_dir, "actor.onnx"), ["history", "depth_out"], ["actions"])
    description = folded_description(description)
    with open(os.path.join(out_dir, "policy.yaml"), "w") as f:
        f.write(f"""\
# Written by tools/pipe_student.py; format: docs/policy-bundles.md, depth: docs/depth.md.
name: {name}
description: >-
{description}
control_hz: 50

joints: [FR_hip_joint, FR_thigh_joint, FR_calf_joint,
         FL_hip_joint, FL_thigh_joint, FL_calf_joint,
         RR_hip_joint, RR_thigh_joint, RR_calf_joint,
         RL_hip_joint, RL_thigh_joint, RL_calf_joint]
default_pose: {{hip: 0.0, thigh: 0.8, calf: -1.5}}   # rad
kp: 20.0                        # N*m/rad
kd: 0.5                         # N*m*s/rad
command_ranges: {{vx: [0.0, 1.0], vy: [-0.3, 0.3], wz: [-1.0, 1.0]}}

action:
  from: actor.actions
  scale: {{hip: 0.125, thigh: 0.25, calf: 0.25}}
  clip: 100.0

{depth_spec}

observations:
  - name: proprio               # {PROPRIO} values
    clip: 100.0
    terms:
{PROPRIO_TERMS}
  - name: history               # the last {HISTORY} proprio frames, oldest first
    clip: 100.0
    history: {{length: {HISTORY}, order: oldest_first, layout: by_frame, init: first_frame}}
    terms:
{PROPRIO_TERMS}

stages:
  - name: encoder               # depth thread: one run per camera frame, at most 10 Hz
    model: encoder.onnx
    rate_hz: 10
    inputs: {{depth: depth.image}}
  - name: head                  # control loop, every 5th step, on the newest published latent
    model: head.onnx
    rate_hz: 10
    inputs: {{latent: encoder.latent, proprio: observation.proprio}}
    recurrent: [{{input: h_in, output: h_out}}]
  - name: actor
    model: actor.onnx
    rate_hz: 50
    inputs: {{history: observation.history, depth_out: head.depth_out}}
""")


def main():
    warnings.filterwarnings("ignore")  # torch.onnx's export chatter; the graphs are checked by the tests
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    ref = sub.add_parser("reference", help="write the untrained reference bundle")
    ref.add_argument("out_dir")
    ref.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    write_bundle(Student(), args.out_dir, "go2_pipe_student_reference",
                 "Untrained depth student with seeded random weights: the reference for burrow's depth "
                 "plumbing, tests and benchmarks (issue 7). It does not walk. The trained student is "
                 "go2_pipe_student.")
    print(f"pipe_student: wrote {args.out_dir}", file=sys.stderr)


if __name__ == "__main__":
    main()
