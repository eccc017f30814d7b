#!/usr/bin/python3
"""Checks tools/depth_reference.py against the libraries people compare with, and its command line.

- linear = OpenCV INTER_LINEAR and torch bilinear (align_corners=False);
- area = OpenCV INTER_AREA when both axes shrink or both grow, and OpenCV's two one-axis passes
  when one shrinks and the other grows; = torch adaptive_avg_pool2d for integer ratios only;
- nearest = torch 'nearest-exact' and OpenCV INTER_NEAREST_EXACT except where an output centre
  falls exactly on a source pixel boundary: there the reference takes the pixel to the right
  (floor), while the libraries' rounded arithmetic (torch: float scale; OpenCV: 16.16 fixed point)
  may give the one to the left;
- the command line reads 16-bit PNG / .npy frames and a policy.yaml depth: block or JSON spec.

Run: /usr/bin/python3 tests/policy/depth_reference_test.py (ctest: depth_reference_test).
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOL = os.path.join(REPO, "tools", "depth_reference.py")
sys.path.insert(0, os.path.join(REPO, "tools"))
import depth_reference as ref  # noqa: E402

try:
    import cv2
except ImportError:
    cv2 = None
try:
    import torch
    import torch.nn.functional as F
except ImportError:
    torch = None

# (in_h, in_w, out_h, out_w): the EP crop, D435 crops, 848x480, odd ratios, integer ratios.
SHRINK = [(58, 98, 58, 87), (226, 396, 58, 87), (240, 424, 58, 87), (480, 848, 58, 87), (17, 23, 5, 7),
          (116, 174, 58, 87)]
GROW = [(30, 40, 58, 87), (5, 7, 17, 23), (58, 87, 116, 174)]
MIXED = [(40, 120, 58, 87), (100, 20, 58, 87)]
NO_OPENCV = "python3-opencv not installed (scripts/debian-packages.txt): OpenCV cross-check skipped"
NO_TORCH = "python3-torch not installed: torch cross-check skipped"


def boundary_ties(ih, iw, oh, ow):
    """[oh, ow] mask of outputs whose centre (i + 0.5) * in / out is an integer in either axis."""
    on_row = ((2 * np.arange(oh) + 1) * ih) % (2 * oh) == 0
    on_col = ((2 * np.arange(ow) + 1) * iw) % (2 * ow) == 0
    return on_row[:, None] | on_col[None, :]


def index_image(ih, iw):
    """Each pixel holds its own index, so a nearest resample shows which pixel it took."""
    rows, cols = np.mgrid[0:ih, 0:iw]
    return (rows * iw + cols).astype(np.float32)


def random_image(shape, seed):
    return np.random.default_rng(seed).uniform(0.0, 2.0, shape).astype(np.float32)


@unittest.skipIf(cv2 is None, NO_OPENCV)
class AgainstOpenCV(unittest.TestCase):
    def resize(self, image, out_h, out_w, flag):
        return cv2.resize(image, (out_w, out_h), interpolation=flag).astype(np.float64)

    def test_linear_is_inter_linear(self):
        for k, (ih, iw, oh, ow) in enumerate(SHRINK + GROW + MIXED):
            image = random_image((ih, iw), k)
            ours = ref.resample_linear(image.astype(np.float64), oh, ow)
            # OpenCV holds the source coordinate in float32, so each weight may be off by
            # coordinate * 2^-24 per axis; values span 2.
            tolerance = 2.0 * (ih + iw) * 2.0 ** -24 + 1e-6
            np.testing.assert_allclose(ours, self.resize(image, oh, ow, cv2.INTER_LINEAR), rtol=0, atol=tolerance,
                                       err_msg=f"{ih}x{iw} -> {oh}x{ow}")

    def test_area_is_inter_area_when_both_axes_shrink_or_both_grow(self):
        for k, (ih, iw, oh, ow) in enumerate(SHRINK + GROW):
            image = random_image((ih, iw), k)
            ours = ref.resample_area(image.astype(np.float64), oh, ow)
            np.testing.assert_allclose(ours, self.resize(image, oh, ow, cv2.INTER_AREA), rtol=0, atol=1e-6,
                                       err_msg=f"{ih}x{iw} -> {oh}x{ow}")

    def test_area_with_one_axis_shrinking_is_opencvs_two_one_axis_passes(self):
        for k, (ih, iw, oh, ow) in enumerate(MIXED):
            image = random_image((ih, iw), k)
            columns = cv2.resize(image, (ow, ih), interpolation=cv2.INTER_AREA)
            both = self.resize(columns, oh, ow, cv2.INTER_AREA)
            np.testing.assert_allclose(ref.resample_area(image.astype(np.float64), oh, ow), both, rtol=0,
                                       atol=1e-6)
            # OpenCV in one call is not an area average there (docs/depth.md).
            self.assertGreater(np.abs(self.resize(image, oh, ow, cv2.INTER_AREA) - both).max(), 1e-2)

    def test_nearest_is_inter_nearest_exact_except_on_pixel_boundaries(self):
        for ih, iw, oh, ow in SHRINK + GROW + MIXED:
            index = index_image(ih, iw)
            ours = ref.resample_nearest(index.astype(np.float64), oh, ow)
            theirs = self.resize(index, oh, ow, cv2.INTER_NEAREST_EXACT)
            tie = boundary_ties(ih, iw, oh, ow)
            np.testing.assert_array_equal(ours[~tie], theirs[~tie], err_msg=f"{ih}x{iw} -> {oh}x{ow}")


@unittest.skipIf(torch is None, NO_TORCH)
class AgainstTorch(unittest.TestCase):
    def run_torch(self, image, mode, size):
        tensor = torch.from_numpy(image)[None, None]
        if mode == "adaptive":
            return F.adaptive_avg_pool2d(tensor, size)[0, 0].numpy()
        kwargs = {"align_corners": False} if mode == "bilinear" else {}
        return F.interpolate(tensor, size=size, mode=mode, **kwargs)[0, 0].numpy()

    def test_nearest_is_torch_nearest_exact_except_on_pixel_boundaries(self):
        for ih, iw, oh, ow in SHRINK + GROW + MIXED:
            index = index_image(ih, iw).astype(np.float64)
            ours = ref.resample_nearest(index, oh, ow)
            theirs = self.run_torch(index, "nearest-exact", (oh, ow))
            tie = boundary_ties(ih, iw, oh, ow)
            np.testing.assert_array_equal(ours[~tie], theirs[~tie], err_msg=f"{ih}x{iw} -> {oh}x{ow}")

    def test_linear_is_torch_bilinear(self):
        for k, (ih, iw, oh, ow) in enumerate(SHRINK + GROW + MIXED):
            image = random_image((ih, iw), k).astype(np.float64)
            np.testing.assert_allclose(ref.resample_linear(image, oh, ow),
                                       self.run_torch(image, "bilinear", (oh, ow)), rtol=0, atol=1e-12)

    def test_area_is_adaptive_avg_pool_only_for_integer_ratios(self):
        image = random_image((116, 174), 1).astype(np.float64)
        np.testing.assert_allclose(ref.resample_area(image, 58, 87), self.run_torch(image, "adaptive", (58, 87)),
                                   rtol=0, atol=1e-12)
        image = random_image((226, 396), 2).astype(np.float64)  # non-integer: different bins
        self.assertGreater(np.abs(ref.resample_area(image, 58, 87) - self.run_torch(image, "adaptive", (58, 87))).max(),
                           1e-2)


class FillRules(unittest.TestCase):
    def test_farthest_neighbour_takes_the_largest_of_four_unfilled_neighbours(self):
        spec = ref.DepthSpec(camera_width=3, camera_height=3, output_height=3, output_width=3, near_m=0.0,
                             far_m=5.0)
        counts = np.array([[4000, 1000, 0], [3000, 0, 0], [4500, 2000, 0]], dtype=np.uint16)
        filled = ref.fill_invalid(counts, ref.to_metres(counts, 0.001), spec)
        np.testing.assert_allclose(filled, [[4.0, 1.0, 1.0], [3.0, 3.0, 5.0], [4.5, 2.0, 2.0]])


class CommandLine(unittest.TestCase):
    BLOCK = ("depth:\n  camera: {width: 32, height: 24, horizontal_fov_deg: 87}\n"
             "  crop: {bottom: 2, left: 1, right: 3}\n  size: {height: 7, width: 9}\n"
             "  interpolation: linear\n  invalid_fill: farthest_neighbour\n  clip_m: [0.1, 2.0]\n"
             "  output_range: [-0.5, 0.5]\n  temporal_alpha: 0.5\n  delay_frames: 1\n")

    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.frames = np.random.default_rng(3).integers(0, 2500, (3, 24, 32)).astype(np.uint16)
        self.frames[:, 5:9, 10:14] = 0

    def tearDown(self):
        self.dir.cleanup()

    def path(self, name):
        return os.path.join(self.dir.name, name)

    def run_tool(self, *args):
        return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)

    def expected(self, spec, frames, unit=0.001):
        pre = ref.Preprocessor(spec)
        return np.stack([pre.process(f, unit) for f in frames])

    def test_policy_yaml_and_npy_sequence(self):
        with open(self.path("policy.yaml"), "w") as f:
            f.write("name: probe\ncontrol_hz: 50\n" + self.BLOCK)
        names = []
        for k, frame in enumerate(self.frames):
            names.append(self.path(f"f{k}.npy"))
            np.save(names[-1], frame)
        result = self.run_tool("--spec", self.path("policy.yaml"), "--out", self.path("out.npy"), *names)
        self.assertEqual(result.returncode, 0, result.stderr)
        spec = ref.spec_from_yaml_file(self.path("policy.yaml"))
        self.assertEqual((spec.crop_bottom, spec.crop_right, spec.output_width, spec.delay_frames), (2, 3, 9, 1))
        np.testing.assert_array_equal(np.load(self.path("out.npy")), self.expected(spec, self.frames))

    @unittest.skipIf(cv2 is None, NO_OPENCV)
    def test_png_frame_and_json_spec(self):
        cv2.imwrite(self.path("frame.png"), self.frames[0])
        block = yaml.safe_load(self.BLOCK)["depth"]
        spec = ref.spec_from_block(block)
        with open(self.path("spec.json"), "w") as f:
            json.dump({"depth": block}, f)
        result = self.run_tool("--spec", self.path("spec.json"), "--unit", "0.00025", "--out", self.path("o.npy"),
                               self.path("frame.png"))
        self.assertEqual(result.returncode, 0, result.stderr)
        out = np.load(self.path("o.npy"))
        self.assertEqual(out.shape, (7, 9))
        np.testing.assert_array_equal(out, self.expected(spec, self.frames[:1], 0.00025)[0])

    def test_wrong_frame_size_is_an_error(self):
        with open(self.path("depth.yaml"), "w") as f:
            f.write(self.BLOCK)
        np.save(self.path("small.npy"), np.zeros((10, 10), np.uint16))
        result = self.run_tool("--spec", self.path("depth.yaml"), "--out", self.path("x.npy"), self.path("small.npy"))
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("32x24", result.stderr)


if __name__ == "__main__":
    unittest.main()
