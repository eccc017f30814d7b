"""The seed's game-style curriculum: every world has a level; level l is a pipe of radius and obstacle
count interpolated from the first to the last level (radius rounded to the centimetre, so a level
is one compiled world and the batch environment rebuilds only when a world changes level). At the
end of an episode the world moves up if it walked more than `up` x v x T (v its target speed, T the
episode length) or left the pipe, down if it walked less than `down` x v x T. A world that passes
the last level is sent to a random level, so the easy pipes are not forgotten (legged_gym's terrain
curriculum does the same).

Optionally a level also has a wall friction, from `wall_friction: [first, last, until_level]`
(linear up to until_level, then constant). The batch environment draws wall friction per episode
from its randomisation range and takes no per-reset value, so TeacherEnv keeps re-drawing an
episode's seed until the drawn friction lies within `wall_friction_band` of the level's.
"""

import numpy as np


class Curriculum:
    def __init__(self, cfg, num_worlds, rng):
        self.count = int(cfg["levels"])
        if self.count < 1:
            raise ValueError("curriculum.levels must be at least 1")
        t = np.linspace(0.0, 1.0, self.count) if self.count > 1 else np.zeros(1)
        r0, r1 = cfg["radius"]
        o0, o1 = cfg["obstacles"]
        self.radius = np.round(r0 + (r1 - r0) * t, 2)
        self.obstacles = np.rint(o0 + (o1 - o0) * t).astype(np.int64)
        self.wall_friction = None
        if cfg["wall_friction"]:
            f0, f1, until = cfg["wall_friction"]
            self.wall_friction = f0 + (f1 - f0) * np.minimum(np.arange(self.count), until) / max(1, until)
        self.wall_friction_band = float(cfg["wall_friction_band"])
        self.up = float(cfg["up"])
        self.down = float(cfg["down"])
        top = min(int(cfg["initial_max_level"]), self.count - 1)
        self.level = rng.integers(0, top + 1, size=num_worlds)

    def update(self, worlds, walked, target_speed, episode_length_s, passed_exit, rng):
        """Moves the worlds whose episodes ended; returns the mask of those that succeeded (moved up)."""
        expected = target_speed * episode_length_s
        up = passed_exit | (walked > self.up * expected)
        down = ~up & (walked < self.down * expected)
        level = self.level[worlds] + up.astype(np.int64) - down.astype(np.int64)
        beyond = level >= self.count
        level[beyond] = rng.integers(0, self.count, size=int(beyond.sum()))
        self.level[worlds] = np.maximum(level, 0)
        return up

    def histogram(self):
        return np.bincount(self.level, minlength=self.count)

    def state_dict(self):
        return {"level": self.level.copy()}

    def load_state_dict(self, state):
        self.level[:] = state["level"]
