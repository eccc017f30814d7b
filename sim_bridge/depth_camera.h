#pragma once
// DepthCamera: a simulated RealSense D435 depth stream, ray cast from a site of the model.
//
// One ray per pixel through a pinhole with the configured resolution and field of view; the value
// is Z (distance along the optical axis, as the D435's Z16 stream reports), in uint16 millimetres.
// Pixels nearer than min_range or farther than max_range, and rays that hit nothing, read 0 — the
// camera's "no depth". Optional depth-dependent Gaussian noise, stddev = noise_per_m2 * Z².
// Which geoms the rays see is fixed at construction by a geom-group mask (the robot's own geoms
// are in a group the caller leaves out); rays are intersected with that list only (mju_rayGeom),
// which is much cheaper than mj_ray's pass over every geom of the model. A pipe is seen through two
// depth-only cylinders (inner and outer wall surface): a ray that meets one of their end caps inside the
// inner radius has found the pipe's opening and is continued through it, so the pipe looks open at both ends
// and hollow from outside.
//
// Memory model: the ray table (width x height directions in the camera frame), the visible-geom
// list and the frame are allocated at construction; Render() does not allocate and may run in the loop.

#include <array>
#include <cstdint>
#include <vector>

#include <mujoco/mujoco.h>

#include "sim_bridge/internal/seeded_random.h"
#include "sim_bridge/scenario.h"

namespace burrow::sim {

// The depth-only cylinders of a pipe along world x whose axis is at y = 0, z = axis_z.
struct PipeDepthGeoms {
  int inner_geom = -1;  // -1: no pipe
  int outer_geom = -1;
  double x_start = 0.0, x_end = 0.0;  // m, end planes
  double axis_z = 0.0;                // m
  double radius = 0.0;                // m, inner radius
};

// Pinhole intrinsics in pixels (principal point at the image centre).
struct DepthIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
};

class DepthCamera {
 public:
  // `site_id`: the camera site (frame x forward, y left, z up). The rays see the geoms whose group
  // has a nonzero entry in `geom_groups`. `seed` drives the noise. Throws std::invalid_argument for
  // a site id outside the model or a visible mesh/height field (only primitives are ray cast).
  DepthCamera(const mjModel* model, int site_id, const std::array<mjtByte, mjNGROUP>& geom_groups,
              const CameraOptions& options, std::uint64_t seed, PipeDepthGeoms pipe);

  // Renders one frame from the site pose in `data` (kinematics must be current). Real-time safe.
  void Render(const mjData* data);

  // Restarts the noise sequence from the seed (for a reset episode). Real-time safe.
  void RestartNoise() { noise_ = internal::SeededRandom(seed_, internal::RandomStream::kCameraNoise); }

  // The last frame, row-major height x width, mm; 0 = no depth.
  const std::vector<std::uint16_t>& depth_mm() const { return depth_mm_; }
  const DepthIntrinsics& intrinsics() const { return intrinsics_; }
  const CameraOptions& options() const { return options_; }

 private:
  const mjModel* model_;
  int site_id_;
  CameraOptions options_;
  // Nearest visible geom other than skip_geom along from + t * direction (t >= 0): t, or -1;
  // *geom is its id.
  double Cast(const mjData* data, const mjtNum from[3], const mjtNum direction[3], int skip_geom,
              int* geom) const;
  // The same, seeing through the pipe's openings.
  double CastThroughOpenings(const mjData* data, const mjtNum origin[3], const mjtNum direction[3]) const;

  PipeDepthGeoms pipe_;
  DepthIntrinsics intrinsics_;
  std::vector<int> visible_geoms_;
  std::vector<double> rays_;  // height x width x 3, camera frame, forward component 1
  std::vector<std::uint16_t> depth_mm_;
  std::uint64_t seed_;
  internal::SeededRandom noise_;
};

}  // namespace burrow::sim
