#!/usr/bin/python3
"""Golden fixtures for the depth preprocessing test (depth_golden_test.cc), written at test time.

    make_depth_fixtures.py OUT_DIR [--pipe-renderer PATH]

For several cameras, crops and output sizes, a set of synthetic frames (random with holes, smooth
gradients, hole blocks across the crop edges, all-zero, all-beyond-far, a single valid pixel,
values on both sides of the clip range) goes through tools/depth_reference.py for every
interpolation x invalid fill; temporal cases run frame sequences with smoothing and delay. With
--pipe-renderer (built with BURROW_BUILD_SIM) the frames of burrow-sim's simulated D435 in the pipe
scenario are added. OUT_DIR/manifest.json lists the cases; frames are raw little-endian uint16
([frames, height, width]), references raw float64 ([frames, output_height, output_width]).
"""

import argparse
import dataclasses
import json
import os
import subprocess
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "tools"))
import depth_reference as ref  # noqa: E402

INTERPOLATIONS = ref.INTERPOLATIONS
FILLS = ref.INVALID_FILLS

# name: camera (width, height), crop (top, bottom, left, right), output (height, width),
# clip [near, far] m, output range, metres per count
CAMERAS = {
    "extreme_parkour": dict(size=(106, 60), crop=(0, 2, 4, 4), out=(58, 87), clip=(0.0, 2.0),
                            range=(-0.5, 0.5), unit=0.001),
    "d435_424x240": dict(size=(424, 240), crop=(6, 8, 16, 12), out=(58, 87), clip=(0.1, 2.0),
                         range=(0.0, 1.0), unit=0.001),
    "d435_848x480": dict(size=(848, 480), crop=(0, 0, 0, 0), out=(58, 87), clip=(0.15, 3.0),
                         range=(-1.0, 1.0), unit=0.00025),
    "upscale": dict(size=(40, 30), crop=(0, 0, 1, 0), out=(58, 87), clip=(0.0, 2.0),
                    range=(-0.5, 0.5), unit=0.001),
    "mixed_axes": dict(size=(120, 40), crop=(0, 0, 0, 0), out=(58, 87), clip=(0.0, 2.0),
                       range=(0.5, -0.5), unit=0.001),
    "identity": dict(size=(87, 58), crop=(0, 0, 0, 0), out=(58, 87), clip=(0.0, 2.0),
                     range=(-0.5, 0.5), unit=0.001),
    "odd_small": dict(size=(13, 9), crop=(1, 0, 2, 0), out=(4, 5), clip=(0.2, 1.5),
                      range=(-0.5, 0.5), unit=0.001),
}


def make_spec(camera, interpolation, fill, alpha=1.0, delay=0, fov=0.0):
    (w, h), (top, bottom, left, right), (oh, ow) = camera["size"], camera["crop"], camera["out"]
    return ref.DepthSpec(
        camera_width=w, camera_height=h, horizontal_fov_deg=fov,
        crop_top=top, crop_bottom=bottom, crop_left=left, crop_right=right,
        output_height=oh, output_width=ow, interpolation=interpolation, invalid_fill=fill,
        near_m=camera["clip"][0], far_m=camera["clip"][1],
        output_min=camera["range"][0], output_max=camera["range"][1],
        temporal_alpha=alpha, delay_frames=delay)


def synthetic_frames(w, h, unit, rng):
    """uint16 [7, h, w]: random+holes, gradient, hole blocks, all zero, all far, single pixel, two-sided."""
    mm = 0.001 / unit  # counts per mm
    y, x = np.mgrid[0:h, 0:w]
    random = rng.uniform(50, 3500, (h, w)) * mm
    random[rng.random((h, w)) < 0.2] = 0
    gradient = (100 + 3000 * x / max(w - 1, 1) + 800 * y / max(h - 1, 1)) * mm
    holes = gradient.copy()
    for _ in range(6):  # blocks of holes, some on the frame edges and across the crop edges
        r, c = rng.integers(0, h), rng.integers(0, w)
        holes[r:r + rng.integers(1, max(2, h // 4)), c:c + rng.integers(1, max(2, w // 4))] = 0
    holes[:, 0] = 0
    holes[h - 1, :] = 0
    zero = np.zeros((h, w))
    far = np.full((h, w), 6000 * mm)
    single = np.zeros((h, w))
    single[h // 2, w // 3] = 1234 * mm
    two_sided = np.where((x + y) % 2 == 0, 40 * mm, 5000 * mm)  # below near and beyond far
    frames = [random, gradient, holes, zero, far, single, two_sided]
    return np.stack([np.clip(np.round(f), 0, 65535) for f in frames]).astype(np.uint16)


class Writer:
    def __init__(self, out_dir):
        self.out_dir = out_dir
        self.cases = []

    def frames(self, name, counts):
        path = f"{name}.u16"
        counts.astype("<u2").tofile(os.path.join(self.out_dir, path))
        return path

    def case(self, name, spec, unit, counts_path, counts, fx=None):
        pre = ref.Preprocessor(spec)
        expected = np.stack([pre.process(frame, unit) for frame in counts])
        expected_path = f"{name}.f64"
        expected.astype("<f8").tofile(os.path.join(self.out_dir, expected_path))
        case = {"name": name, "spec": dataclasses.asdict(spec), "unit": unit, "frames": len(counts),
                "counts": counts_path, "expected": expected_path,
                "valid_fraction": [ref.valid_fraction(frame, spec) for frame in counts]}
        if fx is not None:
            case["fx"] = fx
        self.cases.append(case)

    def finish(self):
        with open(os.path.join(self.out_dir, "manifest.json"), "w") as f:
            json.dump({"cases": self.cases}, f, indent=1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out_dir")
    parser.add_argument("--pipe-renderer", help="render_pipe_depth executable (simulated D435 in the pipe)")
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    rng = np.random.default_rng(20240607)
    writer = Writer(args.out_dir)

    for camera_name, camera in CAMERAS.items():
        w, h = camera["size"]
        counts = synthetic_frames(w, h, camera["unit"], rng)
        path = writer.frames(camera_name, counts)
        for interpolation in INTERPOLATIONS:
            for fill in FILLS:
                writer.case(f"{camera_name}_{interpolation}_{fill}", make_spec(camera, interpolation, fill),
                            camera["unit"], path, counts)

    # Temporal: a drifting sequence (each frame the previous one shifted, fresh holes).
    camera = CAMERAS["d435_424x240"]
    w, h = camera["size"]
    base = synthetic_frames(w, h, camera["unit"], rng)[0].astype(np.int32)
    sequence = np.stack([np.where(rng.random((h, w)) < 0.1, 0, np.roll(base, 3 * k, axis=1) + 20 * k)
                         for k in range(8)]).clip(0, 65535).astype(np.uint16)
    path = writer.frames("sequence_424x240", sequence)
    for alpha, delay in [(0.3, 2), (0.7, 0), (1.0, 3), (0.5, 1)]:
        for interpolation in INTERPOLATIONS:
            spec = make_spec(camera, interpolation, "farthest_neighbour", alpha, delay)
            writer.case(f"sequence_{interpolation}_alpha{alpha}_delay{delay}", spec, camera["unit"], path, sequence)

    # burrow-sim's D435 in the pipe scenario: the EP crop scaled to 424 x 240 (bottom 8, sides 16).
    if args.pipe_renderer:
        subprocess.run([args.pipe_renderer, args.out_dir], check=True)
        pipe_camera = dict(size=(424, 240), crop=(0, 8, 16, 16), out=(58, 87), clip=(0.0, 2.0),
                           range=(-0.5, 0.5))
        for where in ("entrance", "inside"):
            with open(os.path.join(args.out_dir, f"pipe_{where}.json")) as f:
                meta = json.load(f)
            frame = ref.read_frame(os.path.join(args.out_dir, f"pipe_{where}.png"))
            assert frame.shape == (meta["height"], meta["width"]) == (240, 424), frame.shape
            counts = frame[None]
            path = writer.frames(f"pipe_{where}", counts)
            for interpolation in INTERPOLATIONS:
                for fill in FILLS:
                    spec = make_spec(pipe_camera, interpolation, fill, fov=87.0)
                    writer.case(f"pipe_{where}_{interpolation}_{fill}", spec, meta["depth_unit_m"], path, counts,
                                fx=meta["fx"])
    writer.finish()
    print(f"make_depth_fixtures: {len(writer.cases)} cases in {args.out_dir}")


if __name__ == "__main__":
    main()
