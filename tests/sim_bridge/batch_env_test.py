"""burrow_sim_py (the batch environment's Python module) under Debian's python3 with numpy:
shapes and dtypes, arrays that are stable views on the env's buffers, read-only outputs and
writable inputs, clear exceptions for bad input, reset by index, determinism, the GIL released
during step().

Usage: batch_env_test.py MODULE_DIR SOURCE_DIR [unittest args]
"""

import os
import sys
import threading
import time
import unittest

import numpy as np

MODULE_DIR, SOURCE_DIR = sys.argv[1], sys.argv[2]
sys.path.insert(0, MODULE_DIR)
import burrow_sim_py  # noqa: E402

PIPE = os.path.join(SOURCE_DIR, "config", "scenarios", "pipe.yaml")
FLAT = os.path.join(SOURCE_DIR, "config", "scenarios", "flat.yaml")


def small_camera_pipe_yaml(timestep=None):
    with open(PIPE) as f:
        text = f.read()
    text = text.replace("width: 424", "width: 32").replace("height: 240", "height: 24")
    if timestep is not None:
        text = text.replace("timestep: 0.002", "timestep: %g" % timestep)
    return text


def data_pointer(array):
    return array.__array_interface__["data"][0]


def stand_targets(env):
    # The reset state's joint angles: the stand pose the robots spawn in.
    return np.array(env.q, dtype=np.float32)  # a copy: the view is read-only


class BatchEnvModule(unittest.TestCase):
    def make(self, **kwargs):
        options = dict(scenario_file=PIPE, num_worlds=3)
        options.update(kwargs)
        env = burrow_sim_py.BatchEnv(**options)
        env.kp[:] = 40.0
        env.kd[:] = 1.0
        env.target_speed[:] = 0.5
        return env

    def test_shapes_and_dtypes(self):
        env = burrow_sim_py.BatchEnv(scenario_yaml=small_camera_pipe_yaml(), scenario_name=PIPE,
                                     num_worlds=3, depth=True)
        expected = {
            "kp": ((3, 12), np.float32), "kd": ((3, 12), np.float32),
            "target_speed": ((3,), np.float32), "heading": ((3,), np.float32),
            "imu_quaternion": ((3, 4), np.float32), "imu_gyroscope": ((3, 3), np.float32),
            "imu_accelerometer": ((3, 3), np.float32), "imu_rpy": ((3, 3), np.float32),
            "q": ((3, 12), np.float32), "dq": ((3, 12), np.float32), "ddq": ((3, 12), np.float32),
            "tau_est": ((3, 12), np.float32), "foot_force": ((3, 4), np.float32),
            "command": ((3, 3), np.float32),
            "scan_down": ((3, 12, 11), np.float32), "scan_up": ((3, 12, 11), np.float32),
            "base_lin_vel": ((3, 3), np.float32), "foot_contact_force": ((3, 4, 3), np.float32),
            "friction": ((3, 2), np.float32), "added_mass": ((3,), np.float32),
            "motor_strength": ((3, 12), np.float32), "rewards": ((3, 7), np.float32),
            "done": ((3,), np.uint8), "done_reason": ((3,), np.uint8),
            "progress": ((3,), np.float32), "episode_step": ((3,), np.int32),
            "pipe_radius": ((3,), np.float32), "obstacle_count": ((3,), np.int32),
            "depth": ((3, 24, 32), np.uint16), "depth_fresh": ((3,), np.uint8),
        }
        for name, (shape, dtype) in expected.items():
            array = getattr(env, name)
            self.assertEqual(array.shape, shape, name)
            self.assertEqual(array.dtype, dtype, name)
            self.assertTrue(array.flags["C_CONTIGUOUS"], name)
        self.assertEqual(len(env.reward_names), 7)
        self.assertEqual(env.done_reasons["fell"], 1)
        self.assertEqual(env.physics_steps_per_control, 10)
        self.assertEqual(env.camera_intrinsics["width"], 32)
        self.assertTrue(np.all(env.depth_fresh == 1))  # the reset frame
        self.assertTrue(np.any(env.depth[0] > 0))

    def test_arrays_are_stable_views_on_the_env(self):
        env = self.make()
        q_view = env.q
        rewards_view = env.rewards
        pointers = {name: data_pointer(getattr(env, name)) for name in ("q", "rewards", "kp", "done")}
        before = q_view.copy()
        targets = stand_targets(env)
        for _ in range(3):
            env.step(targets)
        for name, pointer in pointers.items():
            self.assertEqual(data_pointer(getattr(env, name)), pointer, name)
        # The views taken before stepping see the new values.
        self.assertFalse(np.array_equal(q_view, before))
        self.assertTrue(np.array_equal(q_view, env.q))
        self.assertTrue(np.shares_memory(rewards_view, env.rewards))
        self.assertTrue(np.all(env.episode_step == 3))
        self.assertTrue(np.all(np.isfinite(env.rewards)))

    def test_outputs_are_read_only_inputs_writable(self):
        env = self.make()
        with self.assertRaises(ValueError):
            env.q[0, 0] = 1.0
        kp = env.kp
        kp[1, :] = 33.0
        self.assertTrue(np.all(env.kp[1] == 33.0))

    def test_a_view_keeps_the_env_alive(self):
        q = self.make().q  # the env itself is dropped at once
        self.assertEqual(q.shape, (3, 12))
        self.assertTrue(np.all(np.isfinite(q)))

    def test_bad_actions_raise_and_advance_nothing(self):
        env = self.make()
        targets = stand_targets(env)
        with self.assertRaisesRegex(ValueError, r"shape \(3, 12\), got \(3, 11\)"):
            env.step(targets[:, :11])
        with self.assertRaisesRegex(ValueError, r"got \(36\)"):
            env.step(targets.reshape(-1))
        bad = targets.copy()
        bad[2, 5] = np.nan
        with self.assertRaisesRegex(ValueError, r"q_des\[2, 5\] is not finite"):
            env.step(bad)
        with self.assertRaises((TypeError, ValueError)):
            env.step(np.full((3, 12), "x"))
        env.kp[1, 7] = 1e6
        with self.assertRaisesRegex(ValueError, r"world 1, joint 7: kp"):
            env.step(targets)
        env.kp[1, 7] = 40.0
        env.heading[0] = np.inf
        with self.assertRaisesRegex(ValueError, r"world 0: target_speed or heading"):
            env.step(targets)
        env.heading[0] = 0.0
        self.assertTrue(np.all(env.episode_step == 0))
        env.step(targets.astype(np.float64))  # another dtype is converted
        self.assertTrue(np.all(env.episode_step == 1))

    def test_bad_configuration_raises(self):
        with self.assertRaisesRegex(KeyError, "unknown key 'radius_range'"):
            burrow_sim_py.BatchEnv(scenario_file=PIPE, num_worlds=1, randomisation={"radius_range": (0.3, 0.4)})
        with self.assertRaisesRegex(ValueError, "threads must be 1 or 2"):
            burrow_sim_py.BatchEnv(scenario_file=FLAT, num_worlds=1, threads=4)
        with self.assertRaisesRegex(RuntimeError, "frictoin: unknown key"):
            burrow_sim_py.BatchEnv(scenario_yaml=open(FLAT).read().replace("friction:", "frictoin:"),
                                   scenario_name=FLAT, num_worlds=1)
        with self.assertRaisesRegex(ValueError, "exactly one of"):
            burrow_sim_py.BatchEnv(num_worlds=1)

    def test_reset_by_index_leaves_the_others(self):
        env = self.make(randomisation={"added_base_mass": (0.0, 3.0), "radius": (0.3, 0.5)})
        targets = stand_targets(env)
        for _ in range(5):
            env.step(targets)
        q_before = env.q.copy()
        env.reset([1], seeds=[1234], radius=0.35, obstacle_count=2)
        self.assertEqual(list(env.episode_step), [5, 0, 5])
        self.assertTrue(np.array_equal(env.q[[0, 2]], q_before[[0, 2]]))
        self.assertAlmostEqual(float(env.pipe_radius[1]), 0.35, places=6)
        self.assertEqual(int(env.obstacle_count[1]), 2)
        env.reset([1], seeds=[5], radius=0.35, obstacle_count=0, entrance_height=0.0, wall_friction=0.45)
        self.assertAlmostEqual(float(env.friction[1, 1]), 0.45, places=6)
        with self.assertRaisesRegex(ValueError, "entrance_height -0.1 outside"):
            env.reset([1], seeds=[5], entrance_height=-0.1)
        with self.assertRaises(IndexError):
            env.reset([3])
        with self.assertRaisesRegex(ValueError, "need seeds"):
            env.reset([0], radius=0.3)
        env.reset(np.flatnonzero(env.episode_step), seeds=np.array([7, 8], dtype=np.int64))  # numpy indices
        self.assertEqual(list(env.episode_step), [0, 0, 0])
        env.reset(np.int64(2))
        env.reset()
        self.assertTrue(np.all(env.episode_step == 0))
        # A settled reset stands on its feet (foot sensors loaded) at step 0; settle_s is checked.
        env.reset([0, 1], seeds=[5, 5], settle_s=[1.0, 0.0])
        self.assertEqual(list(env.episode_step[:2]), [0, 0])
        self.assertTrue(np.all(env.foot_force[0] > 0) and np.all(env.foot_force[1] == 0), env.foot_force[:2])
        with self.assertRaisesRegex(ValueError, "settle_s -1.* outside"):
            env.reset([0], seeds=[5], settle_s=-1.0)
        with self.assertRaisesRegex(ValueError, "settle_s has 1 values for 2 worlds"):
            env.reset([0, 1], seeds=[5, 6], settle_s=[1.0])

    def test_same_seed_same_arrays(self):
        first = self.make(seed=5, randomisation={"motor_strength": (0.9, 1.1)})
        second = self.make(seed=5, randomisation={"motor_strength": (0.9, 1.1)})
        other = self.make(seed=6, randomisation={"motor_strength": (0.9, 1.1)})
        for env in (first, second, other):
            targets = stand_targets(env)
            for k in range(5):
                targets[:, 1] += 0.01 * k
                env.step(targets)
        for name in ("q", "dq", "rewards", "scan_down", "foot_contact_force", "motor_strength"):
            self.assertTrue(np.array_equal(getattr(first, name), getattr(second, name)), name)
        self.assertFalse(np.array_equal(first.motor_strength, other.motor_strength))

    def test_timestep_from_the_scenario_text(self):
        env = burrow_sim_py.BatchEnv(scenario_yaml=small_camera_pipe_yaml(timestep=0.005), scenario_name=PIPE,
                                     num_worlds=1)
        self.assertEqual(env.physics_steps_per_control, 4)
        self.assertAlmostEqual(env.control_period, 0.02)

    def test_step_releases_the_gil(self):
        # One long step (48 worlds, ~10-50 ms); another thread keeps taking timestamps. Holding
        # the GIL would stop it for the whole step; released, its longest pause is a scheduler slice.
        env = self.make(num_worlds=48)
        targets = stand_targets(env)
        stamps = []
        stop = threading.Event()

        def stamp():
            while not stop.is_set():
                stamps.append(time.perf_counter())

        thread = threading.Thread(target=stamp)
        thread.start()
        try:
            time.sleep(0.01)
            start = time.perf_counter()
            env.step(targets)
            end = time.perf_counter()
        finally:
            stop.set()
            thread.join()
        inside = [start] + [t for t in stamps if start < t < end] + [end]
        longest_pause = max(b - a for a, b in zip(inside, inside[1:]))
        self.assertLess(longest_pause, 0.5 * (end - start), "step took %.1f ms" % (1e3 * (end - start)))


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:])
