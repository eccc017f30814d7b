"""The seed's game-style curriculum: every world has a level; level l is a pipe of radius and obstacle
count interpolated from the first to the last level (radius rounded to the centimetre, so a level
is one compiled world and the batch environment rebuilds only when a world changes level). At the
end of an episode the world moves up if it walked more than `up` x v x T (v its target speed, T the
episode length) or left the pipe, down if it walked less than `down` x v x T. A world that passes
the last level is sent to a random level, so the easy pipes are not forgotten (legged_gym's terrain
curriculum does the same).

Every per-level quantity is `[first, last]` (linear over all levels), `[first, last, until_level]`
(linear up to until_level, then constant) or `[first, last, from_level, until_level]` (constant
up to from_level, then linear): so e.g. the radius can stay wide while the entrance step grows.
Optionally a level also has a wall friction and an entrance step height: an episode's wall friction
is drawn uniformly within `wall_friction_band` of its level's, its entrance height is the level's
(rounded to the centimetre: another height is another compiled world). Both go to the batch
environment's reset as overrides. The entrance step is what the warm-started flat-ground walker
cannot climb (it trips with its hind feet and pitches forward onto the pipe floor), so the first
levels have a flush entrance and the step grows with the level (docs/training.md).
"""

import numpy as np


class Curriculum:
    def __init__(self, cfg, num_worlds, rng):
        self.count = int(cfg["levels"])
        if self.count < 1:
            raise ValueError("curriculum.levels must be at least 1")
        self.radius = np.round(self._per_level(cfg["radius"], "radius"), 2)
        self.obstacles = np.rint(self._per_level(cfg["obstacles"], "obstacles")).astype(np.int64)
        self.wall_friction = self._per_level(cfg["wall_friction"], "wall_friction")
        self.wall_friction_band = float(cfg["wall_friction_band"])
        self.entrance_height = self._per_level(cfg["entrance_height"], "entrance_height")
        if self.entrance_height is not None:
            self.entrance_height = np.round(self.entrance_height, 2)
        self.up = float(cfg["up"])
        self.down = float(cfg["down"])
        top = min(int(cfg["initial_max_level"]), self.count - 1)
        self.level = rng.integers(0, top + 1, size=num_worlds)

    def _per_level(self, spec, name):
        """[first, last(, [from_level,] until_level)] -> one value per level; [] -> None."""
        if not spec:
            return None
        if len(spec) not in (2, 3, 4):
            raise ValueError(f"curriculum.{name} must be [first, last], [first, last, until_level], "
                             f"[first, last, from_level, until_level] or [], not {spec}")
        first, last = spec[0], spec[1]
        start = spec[2] if len(spec) == 4 else 0
        until = spec[-1] if len(spec) > 2 else self.count - 1
        if not 0 <= start <= until:
            raise ValueError(f"curriculum.{name}: from_level {start} must be in [0, until_level {until}]")
        span = np.clip(np.arange(self.count) - start, 0, until - start)
        return first + (last - first) * span / max(1, until - start)

    def wall_friction_for(self, worlds, rng):
        """Per-episode wall friction of `worlds` (their level's +- the band), or None (drawn by the env)."""
        if self.wall_friction is None:
            return None
        band = self.wall_friction_band
        return self.wall_friction[self.level[worlds]] + rng.uniform(-band, band, size=len(worlds))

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
