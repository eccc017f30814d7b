#!/usr/bin/python3
"""Reference depth preprocessing in plain numpy: what a policy's `depth:` spec means (docs/depth.md).

The controller's C++ DepthPreprocessor (policy/depth_preprocessor.h) must reproduce this within
1e-5; the golden tests compare the two. This file favours clarity over speed and shares no code
with the C++ one: resampling here is written as sampling (nearest, linear) and as integrals of the
piecewise-constant image (area), not as tap tables.

Per frame: counts -> metres -> fill invalid (0) pixels -> crop -> clip to [near, far] -> resample
to the output size -> map [near, far] linearly to [output_min, output_max] -> temporal smoothing
-> delay.

As a module:
    spec = depth_reference.spec_from_yaml_file("config/policies/x/policy.yaml")
    pre = depth_reference.Preprocessor(spec)
    image = pre.process(counts_uint16, unit_m)     # float64, [output_height, output_width]

As a command:
    tools/depth_reference.py --spec policy.yaml --unit 0.001 frame0.png [frame1.npy ...] --out out.npy
The spec is a policy.yaml (its `depth:` block is used), a YAML file holding just that block, or the
same mapping as JSON. Frames are 16-bit PNGs (read with OpenCV) or .npy uint16 arrays, processed in
order (smoothing and delay carry over); the output is [H, W] for one frame, [N, H, W] for N.
"""

import argparse
import dataclasses
import json
import math
import sys

import numpy as np

INTERPOLATIONS = ("nearest", "linear", "area")
INVALID_FILLS = ("far_clip", "near_clip", "farthest_neighbour")


@dataclasses.dataclass
class DepthSpec:
    """The `depth:` block of policy.yaml, flattened (units: px, m, degrees)."""
    camera_width: int
    camera_height: int
    output_height: int
    output_width: int
    near_m: float
    far_m: float
    horizontal_fov_deg: float = 0.0
    fov_tolerance_deg: float = 3.0
    crop_top: int = 0
    crop_bottom: int = 0
    crop_left: int = 0
    crop_right: int = 0
    interpolation: str = "area"
    invalid_fill: str = "farthest_neighbour"
    output_min: float = -0.5
    output_max: float = 0.5
    temporal_alpha: float = 1.0
    delay_frames: int = 0

    def __post_init__(self):
        if self.interpolation not in INTERPOLATIONS:
            raise ValueError(f"interpolation must be one of {INTERPOLATIONS}, got {self.interpolation!r}")
        if self.invalid_fill not in INVALID_FILLS:
            raise ValueError(f"invalid_fill must be one of {INVALID_FILLS}, got {self.invalid_fill!r}")
        if self.crop_top + self.crop_bottom >= self.camera_height:
            raise ValueError("crop top + bottom leaves no rows")
        if self.crop_left + self.crop_right >= self.camera_width:
            raise ValueError("crop left + right leaves no columns")
        if not 0 <= self.near_m < self.far_m:
            raise ValueError(f"clip_m must satisfy 0 <= near < far, got [{self.near_m}, {self.far_m}]")
        if not 0 < self.temporal_alpha <= 1:
            raise ValueError(f"temporal_alpha must be in (0, 1], got {self.temporal_alpha}")
        if self.delay_frames < 0:
            raise ValueError(f"delay_frames must be >= 0, got {self.delay_frames}")


def spec_from_block(block):
    """DepthSpec from the mapping of policy.yaml's `depth:` block (the same keys in JSON)."""
    known = {"camera", "crop", "size", "interpolation", "invalid_fill", "clip_m", "output_range",
             "temporal_alpha", "delay_frames"}
    unknown = set(block) - known
    if unknown:
        raise ValueError(f"unknown depth keys: {sorted(unknown)}")
    camera = block["camera"]
    crop = block.get("crop", {})
    near, far = block["clip_m"]
    kwargs = dict(camera_width=int(camera["width"]), camera_height=int(camera["height"]),
                  output_height=int(block["size"]["height"]), output_width=int(block["size"]["width"]),
                  near_m=float(near), far_m=float(far))
    # Optional keys: (mapping, key, DepthSpec field, conversion); absent ones keep DepthSpec's default.
    optional = [(camera, "horizontal_fov_deg", "horizontal_fov_deg", float),
                (camera, "fov_tolerance_deg", "fov_tolerance_deg", float),
                (crop, "top", "crop_top", int), (crop, "bottom", "crop_bottom", int),
                (crop, "left", "crop_left", int), (crop, "right", "crop_right", int),
                (block, "temporal_alpha", "temporal_alpha", float),
                (block, "delay_frames", "delay_frames", int)]
    for mapping, key, field, convert in optional:
        if key in mapping.keys():  # not `in mapping`: a crop that is not a mapping must fail
            kwargs[field] = convert(mapping[key])
    for name in ("interpolation", "invalid_fill"):  # as given: DepthSpec checks them
        if name in block:
            kwargs[name] = block[name]
    if "output_range" in block:
        low, high = block["output_range"]
        kwargs.update(output_min=float(low), output_max=float(high))
    return DepthSpec(**kwargs)


def _spec_from_file(path, load):
    """DepthSpec from a file `load` parses: a policy.yaml (its `depth:` block) or only that block."""
    with open(path) as f:
        document = load(f)
    return spec_from_block(document.get("depth", document))


def spec_from_yaml_file(path):
    import yaml
    return _spec_from_file(path, yaml.safe_load)


def spec_from_json_file(path):
    return _spec_from_file(path, json.load)


# --- the steps -----------------------------------------------------------------------------------

def to_metres(counts, unit_m):
    return counts.astype(np.float64) * unit_m


def fill_invalid(counts, metres, spec):
    """Replaces the metres of count-0 pixels by the spec's fill value.

    farthest_neighbour: the largest depth among the pixel's up/down/left/right neighbours in the
    frame as it came (holes are 0 there and so never win), or far_m if all four are holes or
    outside the frame.
    """
    holes = counts == 0
    if spec.invalid_fill == "far_clip":
        return np.where(holes, spec.far_m, metres)
    if spec.invalid_fill == "near_clip":
        return np.where(holes, spec.near_m, metres)
    padded = np.pad(metres, 1)  # holes are 0 m already; the zero border is "no neighbour"
    farthest = np.maximum.reduce([padded[:-2, 1:-1], padded[2:, 1:-1], padded[1:-1, :-2], padded[1:-1, 2:]])
    filled = np.where(farthest > 0, farthest, spec.far_m)
    return np.where(holes, filled, metres)


def crop(image, spec):
    h, w = image.shape
    return image[spec.crop_top:h - spec.crop_bottom, spec.crop_left:w - spec.crop_right]


def resample_nearest(image, out_h, out_w):
    """Each output pixel takes the source pixel under its centre, (i + 0.5) * in / out."""
    in_h, in_w = image.shape
    rows = np.floor((np.arange(out_h) + 0.5) * in_h / out_h).astype(int)
    cols = np.floor((np.arange(out_w) + 0.5) * in_w / out_w).astype(int)
    return image[np.minimum(rows, in_h - 1)][:, np.minimum(cols, in_w - 1)]


def resample_linear(image, out_h, out_w):
    """Bilinear between the four source pixel centres around (i + 0.5) * in / out - 0.5; indices
    beyond the image are clamped to its edge."""
    in_h, in_w = image.shape
    y = (np.arange(out_h) + 0.5) * in_h / out_h - 0.5
    x = (np.arange(out_w) + 0.5) * in_w / out_w - 0.5
    y0, x0 = np.floor(y).astype(int), np.floor(x).astype(int)
    fy, fx = (y - y0)[:, None], (x - x0)[None, :]
    r0, r1 = np.clip(y0, 0, in_h - 1), np.clip(y0 + 1, 0, in_h - 1)
    c0, c1 = np.clip(x0, 0, in_w - 1), np.clip(x0 + 1, 0, in_w - 1)
    top = (1 - fx) * image[r0][:, c0] + fx * image[r0][:, c1]
    bottom = (1 - fx) * image[r1][:, c0] + fx * image[r1][:, c1]
    return (1 - fy) * top + fy * bottom


def resample_area(image, out_h, out_w):
    """Mean of the image over each output pixel's footprint [i * in / out, (i + 1) * in / out) in
    both axes, treating the image as constant over each unit pixel square.

    Computed from the image's integral G(y, x) = integral of the image over [0, y) x [0, x): G is the
    summed-area table at integer points and bilinear in between (exact for a piecewise-constant
    image), and each mean is a rectangle's integral divided by its area.
    """
    in_h, in_w = image.shape
    table = np.zeros((in_h + 1, in_w + 1))
    table[1:, 1:] = image.cumsum(axis=0).cumsum(axis=1)

    def integral(y, x):
        # y: [n] row coordinates in [0, in_h], x: [m] in [0, in_w] -> [n, m]
        r = np.minimum(np.floor(y).astype(int), in_h - 1)
        c = np.minimum(np.floor(x).astype(int), in_w - 1)
        ty, tx = (y - r)[:, None], (x - c)[None, :]
        return ((1 - ty) * (1 - tx) * table[r][:, c] + (1 - ty) * tx * table[r][:, c + 1]
                + ty * (1 - tx) * table[r + 1][:, c] + ty * tx * table[r + 1][:, c + 1])

    y = np.arange(out_h + 1) * in_h / out_h  # footprint edges
    x = np.arange(out_w + 1) * in_w / out_w
    g = integral(y, x)
    boxes = g[1:, 1:] - g[:-1, 1:] - g[1:, :-1] + g[:-1, :-1]
    return boxes / ((in_h / out_h) * (in_w / out_w))


RESAMPLERS = {"nearest": resample_nearest, "linear": resample_linear, "area": resample_area}


def to_output_range(metres, spec):
    fraction = (metres - spec.near_m) / (spec.far_m - spec.near_m)
    return spec.output_min + fraction * (spec.output_max - spec.output_min)


def process_single(counts, unit_m, spec):
    """Steps 1-6 for one frame (no smoothing, no delay): float64 [output_height, output_width]."""
    counts = np.asarray(counts)
    if counts.shape != (spec.camera_height, spec.camera_width):
        raise ValueError(f"frame is {counts.shape[1]}x{counts.shape[0]}, the spec's camera is "
                         f"{spec.camera_width}x{spec.camera_height}")
    metres = fill_invalid(counts, to_metres(counts, unit_m), spec)
    clipped = np.clip(crop(metres, spec), spec.near_m, spec.far_m)
    resampled = RESAMPLERS[spec.interpolation](clipped, spec.output_height, spec.output_width)
    return to_output_range(resampled, spec)


def valid_fraction(counts, spec):
    """Fraction of non-zero counts in the region of interest."""
    return float(np.mean(crop(np.asarray(counts), spec) != 0))


def horizontal_fov_deg(width, fx):
    return math.degrees(2 * math.atan(width / (2 * fx)))


class Preprocessor:
    """Steps 1-8: keeps the smoothing state and the frames the delay holds back."""

    def __init__(self, spec):
        self.spec = spec
        self.reset()

    def reset(self):
        self.smoothed = None
        self.history = []  # smoothed images since reset, oldest first, at most delay + 1

    def process(self, counts, unit_m):
        image = process_single(counts, unit_m, self.spec)
        a = self.spec.temporal_alpha
        self.smoothed = image if self.smoothed is None else a * image + (1 - a) * self.smoothed
        self.history.append(self.smoothed)
        if len(self.history) > self.spec.delay_frames + 1:
            self.history.pop(0)
        return self.history[0]


# --- command line --------------------------------------------------------------------------------

def read_frame(path):
    if path.endswith(".npy"):
        frame = np.load(path)
    else:
        try:
            import cv2
        except ImportError:
            sys.exit("depth_reference: reading PNG frames needs OpenCV for Python (apt-get install python3-opencv)")
        frame = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        if frame is None:
            sys.exit(f"depth_reference: cannot read image {path}")
    if frame.dtype != np.uint16 or frame.ndim != 2:
        sys.exit(f"depth_reference: {path} is {frame.dtype} with shape {frame.shape}, expected a 2-D uint16 image")
    return frame


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--spec", required=True,
                        help="policy.yaml (its depth: block), a YAML file of that block, or the same as .json")
    parser.add_argument("--unit", type=float, default=0.001, help="metres per depth count (default 0.001)")
    parser.add_argument("--out", required=True, help="output .npy (float64)")
    parser.add_argument("frames", nargs="+", help="16-bit PNG or uint16 .npy frames, in order")
    args = parser.parse_args(argv)
    try:
        spec = spec_from_json_file(args.spec) if args.spec.endswith(".json") else spec_from_yaml_file(args.spec)
        pre = Preprocessor(spec)
        outputs = [pre.process(read_frame(path), args.unit) for path in args.frames]
    except (ValueError, KeyError) as error:
        sys.exit(f"depth_reference: {error}")
    np.save(args.out, outputs[0] if len(outputs) == 1 else np.stack(outputs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
