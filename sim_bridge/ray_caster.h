#pragma once
// RayCaster: the nearest hit of a ray against a fixed set of world geoms — what the simulated D435
// (depth_camera.h) and the batch environment's height scan (batch_env.h) see.
//
// The geoms are chosen once by geom group (the robot's own geoms and the pipe's collision staves
// are in groups the callers leave out), and each ray is intersected with that list only
// (mju_rayGeom after a bounding-sphere test): on the flat floor that is 18 ns per ray against
// 140 ns for mj_ray's pass over every geom of the model (docs/sim.md). A pipe is seen as a short
// list of sections along its axis, each hollow and open at both ends:
// - a straight section through two depth-only cylinders (inner and outer wall surface): a ray that
//   meets one of their end caps inside the inner radius has found an opening (the pipe's, or the
//   joint to the next section) and is continued through it; from inside the inner cylinder
//   mju_rayGeom returns its far wall, which is the exact circle;
// - a cone (a reducer's transition; MuJoCo has no cone primitive) in closed form: the nearest of its
//   inner and outer surface and the rings at its ends.
// A world of many visible geoms (a bend's staves: ~500) is indexed by a uniform grid of cubes: a ray
// tests only the geoms that reach the cells it crosses, cell by cell until the nearest hit so far
// comes before the next cell. The hits are those of testing every geom, bit for bit (ties go to the
// lower geom id either way); planes, moving geoms and geoms past the tested-set's capacity are
// tested for every ray.
//
// Memory model: the visible-geom list and the sections are allocated at construction; Cast() does
// not allocate, lock or do I/O, and may run concurrently on different mjData of the same model.

#include <array>
#include <vector>

#include <mujoco/mujoco.h>

namespace burrow::sim {

// One length of pipe along world x between the planes x0 < x1: its inner radius runs linearly from
// r0 to r1, its outer surface lies the wall thickness further out.
struct PipeSection {
  double x0 = 0.0, x1 = 0.0;  // m
  double r0 = 0.0, r1 = 0.0;  // m, inner radius at x0 and x1
  // A straight section's depth-only cylinders (r0 == r1, extending from x0 to x1); -1 for a cone.
  int inner_geom = -1;
  int outer_geom = -1;
  bool cone() const { return inner_geom < 0; }
};

// The depth geometry of a pipe whose axis is at y = 0, z = axis_z. No sections: no pipe.
struct PipeDepthGeoms {
  double axis_z = 0.0;          // m
  double wall_thickness = 0.0;  // m, radially (the cones' outer surface)
  std::vector<PipeSection> sections;
};

class RayCaster {
 public:
  enum class GeomIndex {
    kGridWhenMany,  // a grid once there are kGridMinGeoms static visible geoms
    kNone,          // every visible geom for every ray (the reference the grid is tested against)
  };
  static constexpr int kGridMinGeoms = 64;
  static constexpr double kGridCell = 0.2;  // m, the cells' side (sim_bench: 0.1-0.4 within 10 %)

  // The rays see the geoms whose group has a nonzero entry in `geom_groups`, and the pipe's sections.
  // Throws std::invalid_argument for a visible mesh or height field (only primitives are ray cast).
  RayCaster(const mjModel* model, const std::array<mjtByte, mjNGROUP>& geom_groups, PipeDepthGeoms pipe,
            GeomIndex index = GeomIndex::kGridWhenMany);

  // Ray parameter t >= 0 of the nearest visible surface along origin + t * direction, seeing
  // through the pipe's openings, or -1 when nothing is hit. Uses the geom poses in `data`
  // (kinematics must be current). `direction` need not be unit: t is in its units. Real-time safe.
  double Cast(const mjData* data, const mjtNum origin[3], const mjtNum direction[3]) const;

  bool has_grid() const { return !cell_start_.empty(); }
  const PipeDepthGeoms& pipe() const { return pipe_; }

 private:
  // A grid cell's entry: a geom, and its bit in NearestHit's tested-set when it covers several cells
  // (-1: one cell, never met twice by a ray).
  struct CellEntry {
    int geom;
    int shared;
  };
  static constexpr int kMaxSharedGeoms = 512;

  // Builds the grid over the static geoms among visible_geoms_ (those it indexes leave the list).
  void BuildGrid();
  // Tests geom g and keeps the nearer hit (ties: the lower id) in *nearest / *geom.
  void TestGeom(const mjData* data, const mjtNum from[3], const mjtNum direction[3], double length_sq, int g,
                double* nearest, int* geom) const;
  // The grid's geoms along from + t * direction, cell by cell, while a cell can hold a nearer hit.
  void NearestGridHit(const mjData* data, const mjtNum from[3], const mjtNum direction[3], double length_sq,
                      int skip_geom, double* nearest, int* geom) const;
  // Nearest visible geom other than skip_geom along from + t * direction (t >= 0): t, or -1;
  // *geom is its id.
  double NearestHit(const mjData* data, const mjtNum from[3], const mjtNum direction[3], int skip_geom,
                    int* geom) const;
  // Nearest surface of the cone sections along from + t * direction (0 <= t <= limit; limit -1:
  // unbounded), or -1.
  double NearestConeHit(const mjtNum from[3], const mjtNum direction[3], double limit) const;
  // The straight section whose cylinder `geom` is, or nullptr.
  const PipeSection* StraightSectionOf(int geom) const;

  const mjModel* model_;
  PipeDepthGeoms pipe_;
  int max_openings_;  // two per straight section: a ray crosses each cap plane at most once
  std::vector<int> visible_geoms_;  // tested for every ray: all of them without a grid
  // The grid: cubes of side kGridCell from grid_origin_, grid_cells_ along x, y and z; cell
  // (ix, iy, iz) is c = ix + nx * (iy + ny * iz), its entries cell_entries_[cell_start_[c] ..
  // cell_start_[c + 1]). Empty: no grid.
  double grid_origin_[3] = {0.0, 0.0, 0.0};
  int grid_cells_[3] = {0, 0, 0};
  std::vector<int> cell_start_;
  std::vector<CellEntry> cell_entries_;
};

}  // namespace burrow::sim
