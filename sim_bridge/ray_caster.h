#pragma once
// RayCaster: the nearest hit of a ray against a fixed set of world geoms — what the simulated D435
// (depth_camera.h) and the batch environment's height scan (batch_env.h) see.
//
// The geoms are chosen once by geom group (the robot's own geoms and the pipe's collision staves
// are in groups the callers leave out), and each ray is intersected with that list only
// (mju_rayGeom after a bounding-sphere test): on the flat floor that is 18 ns per ray against
// 140 ns for mj_ray's pass over every geom of the model (docs/sim.md). A pipe is seen through two
// depth-only cylinders (inner and outer wall surface): a ray that meets one of their end caps
// inside the inner radius has found the pipe's opening and is continued through it, so the pipe is
// open at both ends and hollow from outside; from inside the inner cylinder mju_rayGeom returns
// its far wall, which is the exact circle.
//
// Memory model: the visible-geom list is allocated at construction; Cast() does not allocate, lock
// or do I/O, and may run concurrently on different mjData of the same model.

#include <array>
#include <vector>

#include <mujoco/mujoco.h>

namespace burrow::sim {

// The depth-only cylinders of a pipe along world x whose axis is at y = 0, z = axis_z.
struct PipeDepthGeoms {
  int inner_geom = -1;  // -1: no pipe
  int outer_geom = -1;
  double x_start = 0.0, x_end = 0.0;  // m, end planes
  double axis_z = 0.0;                // m
  double radius = 0.0;                // m, inner radius
};

class RayCaster {
 public:
  // The rays see the geoms whose group has a nonzero entry in `geom_groups`. Throws
  // std::invalid_argument for a visible mesh or height field (only primitives are ray cast).
  RayCaster(const mjModel* model, const std::array<mjtByte, mjNGROUP>& geom_groups, PipeDepthGeoms pipe);

  // Ray parameter t >= 0 of the nearest visible surface along origin + t * direction, seeing
  // through the pipe's openings, or -1 when nothing is hit. Uses the geom poses in `data`
  // (kinematics must be current). `direction` need not be unit: t is in its units. Real-time safe.
  double Cast(const mjData* data, const mjtNum origin[3], const mjtNum direction[3]) const;

 private:
  // Nearest visible geom other than skip_geom along from + t * direction (t >= 0): t, or -1;
  // *geom is its id.
  double NearestHit(const mjData* data, const mjtNum from[3], const mjtNum direction[3], int skip_geom,
                    int* geom) const;

  const mjModel* model_;
  PipeDepthGeoms pipe_;
  std::vector<int> visible_geoms_;
};

}  // namespace burrow::sim
