#include "sim_bridge/ray_caster.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace burrow::sim {

RayCaster::RayCaster(const mjModel* model, const std::array<mjtByte, mjNGROUP>& geom_groups,
                     PipeDepthGeoms pipe)
    : model_(model), pipe_(pipe) {
  for (int g = 0; g < model->ngeom; ++g) {
    const int group = model->geom_group[g];
    if (group < 0 || group >= mjNGROUP || !geom_groups[group]) continue;
    if (model->geom_type[g] == mjGEOM_MESH || model->geom_type[g] == mjGEOM_HFIELD) {
      throw std::invalid_argument("RayCaster: geom " + std::to_string(g) +
                                  " is a mesh or height field; only primitives are ray cast");
    }
    visible_geoms_.push_back(g);
  }
}

double RayCaster::NearestHit(const mjData* data, const mjtNum from[3], const mjtNum direction[3],
                             int skip_geom, int* geom) const {
  double nearest = -1.0;
  *geom = -1;
  const double length_sq =
      direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2];
  for (const int g : visible_geoms_) {
    if (g == skip_geom) continue;
    // Bounding-sphere cull (planes have rbound 0: never culled).
    const double rbound = model_->geom_rbound[g];
    if (rbound > 0.0) {
      const mjtNum* c = data->geom_xpos + 3 * g;
      const double v[3] = {c[0] - from[0], c[1] - from[1], c[2] - from[2]};
      const double along = v[0] * direction[0] + v[1] * direction[1] + v[2] * direction[2];
      const double dist_sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
      if (dist_sq > rbound * rbound &&
          (along < 0.0 || dist_sq - along * along / length_sq > rbound * rbound)) {
        continue;
      }
    }
    const double t = mju_rayGeom(data->geom_xpos + 3 * g, data->geom_xmat + 9 * g, model_->geom_size + 3 * g,
                                 from, direction, model_->geom_type[g]);
    if (t >= 0.0 && (nearest < 0.0 || t < nearest)) {
      nearest = t;
      *geom = g;
    }
  }
  return nearest;
}

double RayCaster::Cast(const mjData* data, const mjtNum origin[3], const mjtNum direction[3]) const {
  // A hit within this distance of an end plane is on the cap.
  constexpr double kCapTolerance = 1e-6;
  // A ray passes at most through the entrance and the exit.
  constexpr int kMaxOpenings = 2;
  mjtNum from[3] = {origin[0], origin[1], origin[2]};
  double travelled = 0.0;
  for (int opening = 0; opening <= kMaxOpenings; ++opening) {
    // From inside the inner cylinder its far wall always comes before the outer one.
    const bool inside = pipe_.inner_geom >= 0 && from[0] > pipe_.x_start && from[0] < pipe_.x_end &&
                        std::hypot(from[1], from[2] - pipe_.axis_z) < pipe_.radius;
    int geom = -1;
    const double t = NearestHit(data, from, direction, inside ? pipe_.outer_geom : -1, &geom);
    if (t < 0.0) return -1.0;
    if (geom != pipe_.inner_geom && geom != pipe_.outer_geom) return travelled + t;
    const double hit[3] = {from[0] + t * direction[0], from[1] + t * direction[1],
                           from[2] + t * direction[2]};
    const bool on_cap =
        std::fabs(hit[0] - pipe_.x_start) < kCapTolerance || std::fabs(hit[0] - pipe_.x_end) < kCapTolerance;
    if (!on_cap || std::hypot(hit[1], hit[2] - pipe_.axis_z) >= pipe_.radius) {
      return travelled + t;
    }
    // Through the opening: continue just past the cap plane.
    const double nudge = 2 * kCapTolerance / std::fmax(std::fabs(direction[0]), 1e-9);
    travelled += t + nudge;
    for (int k = 0; k < 3; ++k) from[k] = hit[k] + nudge * direction[k];
  }
  return -1.0;
}

}  // namespace burrow::sim
