#pragma once
// A MuJoCo contact filter (mjcb_contactfilter) that decides like MuJoCo 2.2.2's built-in one and
// also drops the box pairs the built-in bounding-sphere test lets through although they cannot
// touch.
//
// 2.2.2 has no mid phase: a geom pair that passes contype/conaffinity is culled only by bounding
// spheres, and the sphere of a 16 m pipe stave holds the whole pipe, so every trunk/hip/thigh geom
// ran box-box or MPR collision against every wall stave in every physics step, touching none
// (docs/sim.md, "Throughput"). This filter first applies the built-in rules (contype/conaffinity,
// same weld body, the parent filter unless disabled), then discards a pair when one geom is a box
// and the other, a primitive, has its bounding sphere grown by the pair's margin wholly outside
// that box. Such geoms are farther apart than the margin, so the narrow phase would have returned
// no contact: the contacts, and so every trajectory, are bit-identical to the built-in filter's
// (sim_contact_filter_test), for any model.
//
// mjcb_contactfilter is process-wide; SimRobot installs the filter once per process.
// The filter reads the model and data only: real-time safe, no allocation, no lock.

#include <mujoco/mujoco.h>

namespace burrow::sim::internal {

// mjfConFilt: nonzero discards the pair (g1, g2); the positions in `d` are this step's.
int CullingContactFilter(const mjModel* m, mjData* d, int g1, int g2);

// Sets mjcb_contactfilter to CullingContactFilter.
void InstallContactFilter();

}  // namespace burrow::sim::internal
