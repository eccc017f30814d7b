#pragma once
// Scene MJCF: one complete MuJoCo model — physics options, the world the scenario asks for and the
// robot from robot_mjcf.h — generated as text and fully determined by the scenario and its seed.
//
// Worlds (all world geoms have priority 2, condim 6 and the foot's solimp, so the scenario's
// friction is what the feet get: MuJoCo takes the contact parameters of the higher-priority geom,
// and the robot's feet have priority 1):
//   flat: an infinite plane.
//   pipe: a box platform (top at z = 0) centred on the spawn point, then a pipe along +x built from
//         box staves whose inner faces are tangent to radius r, inner bottom raised by
//         entrance_height, then an exit platform level with the inner bottom; no plane anywhere
//         under the pipe, but a bed under its entrance (kPipeBedGeom). Optionally a concentric
//         reducer to another radius (tilted staves, a pyramid frustum), a horizontal bend (mitred
//         straight segments, then a straight exit in the new direction) and floor stretches of
//         other friction (cut floor staves). Collision is split by bitmask (measured in the
//         project's pipe representation notes: 2.5x faster walking, identical foot contacts):
//         floor staves (within 45 deg of the bottom) touch only the feet (kContactFoot), the
//         other staves only trunk/head/hips/thighs (kContactBody);
//         obstacles touch everything. With wall_collision "duct" the upper staves are replaced by
//         three boxes (walls at |y| = r, roof at the crown) for trunk/head/hips/thighs, the notes'
//         fastest correct representation for centred walking. The staves are in
//         kGroupPipeCollision and invisible to the camera; per straight section up to a reducer
//         or a bend two exact cylinders in kGroupPipeDepth (inner and outer wall surface,
//         colliding with nothing) are what the depth rays see (RayCaster treats their caps as
//         openings, and intersects a reducer's transition, a cone, itself); beyond a bend's start
//         the rays see the bend's staves themselves.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/robot_model.h"
#include "sim_bridge/pipe_centreline.h"
#include "sim_bridge/scenario.h"

namespace burrow::sim {

// The ground the robot spawns on: the flat world's plane, the pipe world's entry platform.
inline constexpr const char* kFloorGeom = "floor";
inline constexpr const char* kPlatformGeom = "platform";
// The pipe world's exit platform: level with the pipe's inner bottom, as long and wide as the entry one.
inline constexpr const char* kExitPlatformGeom = "exit_platform";
// The block the pipe's entrance rests on: from the platform up to 4 cm under the inner bottom, as
// wide as the wall, so that nothing gets in under the wall's end (ground, like the platforms).
inline constexpr const char* kPipeBedGeom = "pipe_bed";
// Obstacle i's box geom is named kObstacleGeomPrefix + i.
inline constexpr const char* kObstacleGeomPrefix = "obstacle";
// Past a bend's start, run j's walls (the chords from 1 on, then the exit straight) are the static
// body kPipeRunBodyPrefix + j: world geoms are those welded to the world, not just body 0's.
inline constexpr const char* kPipeRunBodyPrefix = "pipe_run_";
// Piece p of floor stave k inside friction patch i is named kFrictionPatchGeomPrefix + i + "_stave"
// + k + "_" + p; such pieces keep their own friction when an episode varies the wall's.
inline constexpr const char* kFrictionPatchGeomPrefix = "patch";
// Names of the depth-only pipe cylinders: the (first) straight section's, and a reducer's exit section's.
inline constexpr const char* kPipeDepthInnerGeom = "pipe_depth_inner";
inline constexpr const char* kPipeDepthOuterGeom = "pipe_depth_outer";
inline constexpr const char* kPipeDepthExitInnerGeom = "pipe_depth_exit_inner";
inline constexpr const char* kPipeDepthExitOuterGeom = "pipe_depth_exit_outer";

// One box standing on the inner pipe wall.
struct Obstacle {
  // m, centre along the pipe: x_start + its distance along the centre line (its world x in a
  // straight pipe; past a bend ObstacleBoxOf places it on the exit straight).
  double x;
  double angle;   // rad around the axis, 0 at the bottom, positive toward +y
  double height;  // m it stands in from the wall (radially)
  double length;  // m along the axis
  double width;   // m around the circumference
};

// Where the pipe is, for tests, depth-group selection and ground truth.
struct PipeLayout {
  double radius = 0.0;   // m, inner radius at the entrance
  double axis_z = 0.0;   // m, axis height (the axis is at y = 0)
  double x_start = 0.0;  // m, entrance plane
  // m, x_start + the pipe's length: the exit plane of a straight pipe. With a bend the exit is at
  // centreline.PoseAt(length), and x_start + s stands for s along the centre line (Obstacle::x).
  double x_end = 0.0;
  PipeCentreline centreline;  // straight along +x from x_start without a bend
  int bend_segments = 0;      // mitred straight segments of the bend's walls (0: no bend)
  // The reducer's transition, in which the inner radius runs linearly from `radius` to
  // exit_radius; without a reducer both ends are x_end and exit_radius is radius.
  double reducer_start_x = 0.0;
  double reducer_end_x = 0.0;
  double exit_radius = 0.0;   // m
  int stave_count = 0;        // staves around the circumference
  int floor_stave_count = 0;  // of which touch the feet
  std::vector<Obstacle> obstacles;

  bool has_reducer() const { return reducer_end_x > reducer_start_x; }
  // Where the depth cylinders end (world x): the reducer's or the bend's start, else the exit.
  double depth_cylinders_end_x() const {
    return centreline.has_bend() ? x_start + centreline.bend_start() : reducer_start_x;
  }
  // Inner radius of the cross-section at x (the entrance's before the pipe, the exit's past it).
  double RadiusAt(double x) const;
};

struct SceneMjcf {
  std::string xml;
  bool has_pipe = false;
  PipeLayout pipe;  // valid when has_pipe
};

// Fewest equal mitred segments (chords between points of the centre line's arc) that keep the
// chords within `max_chord_error` of the bend's centre line. 0 without a bend.
int BendSegments(const PipeCentreline& centreline, double max_chord_error);

// Smallest multiple of 8 staves whose polygon (inner faces tangent to `radius`) deviates from the
// circle by at most `max_chord_error` at its corners. Multiples of 8 put a face at the bottom and
// faces centred at +-45 deg, where floor and wall staves meet.
int StaveCount(double radius, double max_chord_error);

// The pipe's layout (geometry, and obstacles drawn from `seed`, stream kWorldLayout), as
// GenerateSceneMjcf lays it out. Load time only.
PipeLayout LayOutPipe(const PipeOptions& pipe, std::uint64_t seed);
// Redraws every obstacle of `layout` (keeping their number) as LayOutPipe does for `seed`, so a
// compiled world can take another seed's obstacles without recompiling. Does not allocate.
void DrawObstacles(const PipeOptions& pipe, std::uint64_t seed, PipeLayout* layout);

// An obstacle's box geom in the world frame.
struct ObstacleBox {
  std::array<double, 3> pos;        // m
  std::array<double, 4> quat;       // w, x, y, z
  std::array<double, 3> half_size;  // m
};
ObstacleBox ObstacleBoxOf(const PipeOptions& pipe, const PipeLayout& layout, const Obstacle& obstacle);

// Builds the scene. Throws common::ConfigError (from the robot generation). Load time only.
SceneMjcf GenerateSceneMjcf(const Scenario& scenario, const common::RobotModel& robot);

}  // namespace burrow::sim
