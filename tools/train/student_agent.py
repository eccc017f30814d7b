"""The depth student (tools/pipe_student.py Student) run the way burrow's PolicyRuntime runs its bundle,
for every world of a batch environment at once:

  depth    each fresh camera frame (the env's `depth`, `depth_fresh` 1) goes through
           burrow_sim_py.DepthPreprocessor, which is policy/'s DepthPreprocessor built from the bundle's
           own `depth:` spec by burrow's bundle loader, so the image is the one the controller makes;
           the encoder turns it into the newest latent (the depth thread's job on the robot).
  head     every 5th control step since the reset (10 Hz at 50 Hz), on the newest latent and this
           step's proprioception, carrying the GRU state; a new episode starts from zeros.
  actor    every step, on the 10-frame proprioception history (oldest first, filled with the first
           frame at the reset: `init: first_frame`) and the head's latest output.

The proprioception frame is the first 49 values of the teacher's observation (the same
PROPRIO_TERMS, the same clip), so the teacher's observation feeds both.
"""

import numpy as np
import torch

from pipe_student import DEPTH_OUT, HIDDEN, HISTORY, IMAGE, LATENT, PROPRIO

DEPTH_UNIT_M = 0.001  # the batch environment's depth counts are millimetres (docs/sim.md, Arrays)
HEAD_RATE_HZ = 10.0   # the head's rate_hz in pipe_student.write_bundle


class StudentAgent:
    def __init__(self, student, bundle_dir, robot_description, num_worlds, sim, control_hz):
        self.student = student
        n = self.num_worlds = num_worlds
        self.pre = [sim.DepthPreprocessor(bundle_dir, robot_description) for _ in range(n)]
        if tuple(self.pre[0].output_size) != IMAGE:
            raise ValueError(f"{self.pre[0].file}: depth size {self.pre[0].output_size}, the student needs {IMAGE}")
        if self.pre[0].temporal_alpha != 1.0:
            # A resume restores the preprocessors by replaying their delay ring (state_dict), which is
            # the whole state only without smoothing.
            raise ValueError(f"{self.pre[0].file}: depth.temporal_alpha must be 1 for tools/train")
        self.ring = self.pre[0].delay_frames + 1
        self.head_every = int(round(control_hz / HEAD_RATE_HZ))
        self.history = np.zeros((n, HISTORY, PROPRIO), np.float32)
        self.image = np.zeros((n,) + IMAGE, np.float32)    # the newest preprocessed image
        self.latent = np.zeros((n, LATENT), np.float32)     # the newest encoder output
        self.depth_out = np.zeros((n, DEPTH_OUT), np.float32)
        self.hidden = np.zeros((n, HIDDEN), np.float32)
        self.frames = [[] for _ in range(n)]  # raw frames fed since the reset, the last `ring`

    def observe(self, proprio, age, depth, depth_fresh, keep=None):
        """Takes in the state after a reset or step: proprio [N, 49], age [N] control steps since the
        reset, the env's depth [N, H, W] and depth_fresh [N]; `keep` [N] False drops a fresh frame (as
        a camera that lost it). Returns (fresh, head_due, start) masks [N]."""
        start = np.asarray(age) == 0
        for w in np.flatnonzero(start):
            self.pre[w].reset()
            self.frames[w].clear()
        self.history[start] = proprio[start][:, None]
        self.latent[start] = 0.0
        self.depth_out[start] = 0.0
        self.hidden[start] = 0.0
        going = ~start
        self.history[going, :-1] = self.history[going, 1:]
        self.history[going, -1] = proprio[going]
        fresh = np.asarray(depth_fresh) == 1
        if keep is not None:
            fresh &= keep
        for w in np.flatnonzero(fresh):
            frame = np.array(depth[w])
            self.image[w] = self.pre[w].process(frame, DEPTH_UNIT_M)
            self.frames[w] = (self.frames[w] + [frame])[-self.ring:]
        head_due = np.asarray(age) % self.head_every == 0
        return fresh, head_due, start

    def act(self, proprio, fresh, head_due):
        """The student's raw actions [N, 12] for this step (after observe); updates latent and head."""
        s = self.student
        with torch.no_grad():
            if fresh.any():
                self.latent[fresh] = s.encoder(torch.from_numpy(self.image[fresh][:, None])).numpy()
            if head_due.any():
                out, h = s.head(torch.from_numpy(self.latent[head_due]), torch.from_numpy(proprio[head_due]),
                                torch.from_numpy(self.hidden[head_due])[None])
                self.depth_out[head_due] = out.numpy()
                self.hidden[head_due] = h[0].numpy()
            return s.actor(torch.from_numpy(self.history), torch.from_numpy(self.depth_out)).numpy()

    def state_dict(self):
        return {"history": self.history.copy(), "image": self.image.copy(), "latent": self.latent.copy(),
                "depth_out": self.depth_out.copy(), "hidden": self.hidden.copy(),
                "frames": [[f.copy() for f in frames] for frames in self.frames]}

    def load_state_dict(self, state):
        """Restores the recurrent state and each preprocessor by replaying its last frames; raises if the
        replayed image is not the saved one, bit for bit."""
        for key in ("history", "image", "latent", "depth_out", "hidden"):
            getattr(self, key)[:] = state[key]
        for w, frames in enumerate(state["frames"]):
            self.pre[w].reset()
            self.frames[w] = [np.array(f) for f in frames]
            image = None
            for frame in self.frames[w]:
                image = self.pre[w].process(frame, DEPTH_UNIT_M)
            if image is not None and image.tobytes() != self.image[w].tobytes():
                raise RuntimeError(f"resume: world {w}'s replayed depth image differs from the checkpoint's")
