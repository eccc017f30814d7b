#include "sim_bridge/ray_caster.h"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "sim_bridge/internal/mujoco_model.h"

namespace burrow::sim {
namespace {

// Smaller of two ray parameters where -1 is no hit.
double Nearer(double a, double b) { return a < 0.0 || (b >= 0.0 && b < a) ? b : a; }

// Nearest t >= 0 at which from + t * d meets the surface of revolution about the axis (y = 0,
// z = axis_z) whose radius runs linearly from radius0 at x0 to radius1 at x1, between those planes;
// -1 for none.
double ConeSurfaceHit(double x0, double x1, double radius0, double radius1, double axis_z,
                      const mjtNum from[3], const mjtNum d[3]) {
  // |(y, z - axis_z)|^2 = R(x)^2 along the ray is a t^2 + 2 b t + c = 0, with R linear in t.
  const double slope = (radius1 - radius0) / (x1 - x0);
  const double y = from[1], w = from[2] - axis_z;
  const double radius = radius0 + slope * (from[0] - x0);  // R at the ray's origin
  const double a = d[1] * d[1] + d[2] * d[2] - slope * slope * d[0] * d[0];
  const double b = y * d[1] + w * d[2] - slope * d[0] * radius;
  const double c = y * y + w * w - radius * radius;
  double roots[2] = {-1.0, -1.0};
  if (a == 0.0) {  // along a generator of the cone: one crossing
    if (b != 0.0) roots[0] = -c / (2 * b);
  } else {
    const double discriminant = b * b - a * c;
    if (discriminant < 0.0) return -1.0;
    const double q = -(b + std::copysign(std::sqrt(discriminant), b));  // no cancellation
    roots[0] = q / a;
    if (q != 0.0) roots[1] = c / q;
  }
  double nearest = -1.0;
  for (const double t : roots) {
    const double x = from[0] + t * d[0];
    if (t >= 0.0 && x >= x0 && x <= x1) nearest = Nearer(nearest, t);
  }
  return nearest;
}

// Where from + t * d (t >= 0) crosses the plane x = x_plane between radius_in and radius_out
// from the axis: t, or -1.
double RingHit(double x_plane, double radius_in, double radius_out, double axis_z, const mjtNum from[3],
               const mjtNum d[3]) {
  if (d[0] == 0.0) return -1.0;
  const double t = (x_plane - from[0]) / d[0];
  if (t < 0.0) return -1.0;
  const double y = from[1] + t * d[1], w = from[2] + t * d[2] - axis_z;
  const double rho_sq = y * y + w * w;
  return rho_sq >= radius_in * radius_in && rho_sq <= radius_out * radius_out ? t : -1.0;
}

// A static geom lies within `radius` of the segment a-b (a box's, capsule's or cylinder's long axis;
// a point for other shapes).
struct Footprint {
  double a[3], b[3];
  double radius;
};

Footprint FootprintOf(const mjModel* m, int g) {
  mjtNum pos[3], quat[4];
  mju_copy3(pos, m->geom_pos + 3 * g);
  mju_copy4(quat, m->geom_quat + 4 * g);
  for (int b = m->geom_bodyid[g]; b != 0; b = m->body_parentid[b]) {
    mjtNum parent_pos[3], parent_quat[4];
    mju_mulPose(parent_pos, parent_quat, m->body_pos + 3 * b, m->body_quat + 4 * b, pos, quat);
    mju_copy3(pos, parent_pos);
    mju_copy4(quat, parent_quat);
  }
  mjtNum mat[9];
  mju_quat2Mat(mat, quat);
  const mjtNum* size = m->geom_size + 3 * g;
  int axis = -1;
  double half_length = 0.0, radius = m->geom_rbound[g];
  if (m->geom_type[g] == mjGEOM_BOX) {
    axis = size[0] >= size[1] && size[0] >= size[2] ? 0 : size[1] >= size[2] ? 1 : 2;
    half_length = size[axis];
    radius = std::hypot(size[(axis + 1) % 3], size[(axis + 2) % 3]);
  } else if (m->geom_type[g] == mjGEOM_CAPSULE || m->geom_type[g] == mjGEOM_CYLINDER) {
    axis = 2;
    half_length = size[1];
    radius = size[0];
  }
  Footprint f;
  f.radius = radius;
  for (int k = 0; k < 3; ++k) {
    const double e = axis < 0 ? 0.0 : mat[3 * k + axis] * half_length;  // the long axis in the world
    f.a[k] = pos[k] - e;
    f.b[k] = pos[k] + e;
  }
  return f;
}

// Distance from p to the footprint's segment.
double DistanceToSegment(const Footprint& f, const double p[3]) {
  double s[3], v[3];
  for (int k = 0; k < 3; ++k) {
    s[k] = f.b[k] - f.a[k];
    v[k] = p[k] - f.a[k];
  }
  const double length_sq = mju_dot3(s, s);
  const double u = length_sq > 0.0 ? std::clamp(mju_dot3(v, s) / length_sq, 0.0, 1.0) : 0.0;
  for (int k = 0; k < 3; ++k) v[k] -= u * s[k];
  return mju_norm3(v);
}

}  // namespace

RayCaster::RayCaster(const mjModel* model, const std::array<mjtByte, mjNGROUP>& geom_groups,
                     PipeDepthGeoms pipe, GeomIndex index)
    : model_(model),
      pipe_(std::move(pipe)),
      max_openings_(2 * static_cast<int>(std::count_if(pipe_.sections.begin(), pipe_.sections.end(),
                                                       [](const PipeSection& s) { return !s.cone(); }))) {
  for (int g = 0; g < model->ngeom; ++g) {
    const int group = model->geom_group[g];
    if (group < 0 || group >= mjNGROUP || !geom_groups[group]) continue;
    if (model->geom_type[g] == mjGEOM_MESH || model->geom_type[g] == mjGEOM_HFIELD) {
      throw std::invalid_argument("RayCaster: geom " + std::to_string(g) +
                                  " is a mesh or height field; only primitives are ray cast");
    }
    visible_geoms_.push_back(g);
  }
  if (index == GeomIndex::kGridWhenMany) BuildGrid();
}

void RayCaster::BuildGrid() {
  // A footprint is widened a little, so that a hit on a cell's face is in both cells despite rounding.
  constexpr double kMargin = 1e-3;
  constexpr long kMaxCells = 1 << 21;  // a world spread so wide would not be worth a grid
  std::vector<int> indexed;
  std::vector<Footprint> footprints;
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const int g : visible_geoms_) {
    if (model_->geom_rbound[g] <= 0.0 || !internal::IsStaticGeom(model_, g)) continue;  // planes; moving geoms
    Footprint f = FootprintOf(model_, g);
    f.radius += kMargin;
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min({lo[k], f.a[k] - f.radius, f.b[k] - f.radius});
      hi[k] = std::max({hi[k], f.a[k] + f.radius, f.b[k] + f.radius});
    }
    indexed.push_back(g);
    footprints.push_back(f);
  }
  if (static_cast<int>(indexed.size()) < kGridMinGeoms) return;
  int n[3];
  long cells = 1;
  for (int k = 0; k < 3; ++k) {
    n[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k]) / kGridCell)));
    cells *= n[k];
  }
  if (cells > kMaxCells) return;

  // (cell, entry) of every cell a footprint reaches (the cell's centre within its radius plus half
  // the cell's diagonal); a geom in several cells gets a bit of the tested-set, while bits last.
  const double reach = kGridCell * std::sqrt(3.0) / 2;
  const auto cell_of = [&lo, &n](double v, int k) {
    return std::clamp(static_cast<int>(std::floor((v - lo[k]) / kGridCell)), 0, n[k] - 1);
  };
  std::vector<std::pair<int, CellEntry>> placed;
  std::vector<int> unindexed;
  int shared = 0;
  for (std::size_t g = 0; g < indexed.size(); ++g) {
    const Footprint& f = footprints[g];
    int first_cell[3], last_cell[3];
    for (int k = 0; k < 3; ++k) {
      first_cell[k] = cell_of(std::min(f.a[k], f.b[k]) - f.radius, k);
      last_cell[k] = cell_of(std::max(f.a[k], f.b[k]) + f.radius, k);
    }
    const std::size_t first = placed.size();
    int c[3];
    for (c[2] = first_cell[2]; c[2] <= last_cell[2]; ++c[2]) {
      for (c[1] = first_cell[1]; c[1] <= last_cell[1]; ++c[1]) {
        for (c[0] = first_cell[0]; c[0] <= last_cell[0]; ++c[0]) {
          double centre[3];
          for (int k = 0; k < 3; ++k) centre[k] = lo[k] + (c[k] + 0.5) * kGridCell;
          if (DistanceToSegment(f, centre) <= f.radius + reach)
            placed.push_back({c[0] + n[0] * (c[1] + n[1] * c[2]), {indexed[g], -1}});
        }
      }
    }
    if (placed.size() - first <= 1) continue;
    if (shared == kMaxSharedGeoms) {  // out of bits: tested for every ray instead
      placed.resize(first);
      unindexed.push_back(indexed[g]);
      continue;
    }
    for (std::size_t p = first; p < placed.size(); ++p) placed[p].second.shared = shared;
    ++shared;
  }
  std::stable_sort(placed.begin(), placed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (const auto& p : placed) ++cell_start_[p.first + 1];
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  cell_entries_.reserve(placed.size());
  for (const auto& p : placed) cell_entries_.push_back(p.second);
  for (int k = 0; k < 3; ++k) {
    grid_origin_[k] = lo[k];
    grid_cells_[k] = n[k];
  }

  // What the grid holds leaves the list every ray tests.
  std::vector<int> always;
  for (const int g : visible_geoms_) {
    const bool in_grid = std::find(indexed.begin(), indexed.end(), g) != indexed.end() &&
                         std::find(unindexed.begin(), unindexed.end(), g) == unindexed.end();
    if (!in_grid) always.push_back(g);
  }
  visible_geoms_ = std::move(always);
}

void RayCaster::TestGeom(const mjData* data, const mjtNum from[3], const mjtNum direction[3], double length_sq,
                         int g, double* nearest, int* geom) const {
  // Bounding-sphere cull (planes have rbound 0: never culled).
  const double rbound = model_->geom_rbound[g];
  if (rbound > 0.0) {
    const mjtNum* c = data->geom_xpos + 3 * g;
    const double v[3] = {c[0] - from[0], c[1] - from[1], c[2] - from[2]};
    const double along = v[0] * direction[0] + v[1] * direction[1] + v[2] * direction[2];
    const double dist_sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (dist_sq > rbound * rbound && (along < 0.0 || dist_sq - along * along / length_sq > rbound * rbound)) {
      return;
    }
  }
  const double t = mju_rayGeom(data->geom_xpos + 3 * g, data->geom_xmat + 9 * g, model_->geom_size + 3 * g, from,
                               direction, model_->geom_type[g]);
  if (t >= 0.0 && (*nearest < 0.0 || t < *nearest || (t == *nearest && g < *geom))) {
    *nearest = t;
    *geom = g;
  }
}

void RayCaster::NearestGridHit(const mjData* data, const mjtNum from[3], const mjtNum direction[3],
                               double length_sq, int skip_geom, double* nearest, int* geom) const {
  // Where the ray is inside the grid: t in [t_in, t_out].
  double t_in = 0.0, t_out = HUGE_VAL;
  for (int k = 0; k < 3; ++k) {
    const double lo = grid_origin_[k], hi = lo + grid_cells_[k] * kGridCell;
    if (direction[k] == 0.0) {
      if (from[k] < lo || from[k] > hi) return;
      continue;
    }
    const double ta = (lo - from[k]) / direction[k], tb = (hi - from[k]) / direction[k];
    t_in = std::max(t_in, std::min(ta, tb));
    t_out = std::min(t_out, std::max(ta, tb));
  }
  if (t_in > t_out) return;
  // Cell by cell along the ray (Amanatides and Woo's traversal).
  int cell[3], step[3];
  double next[3], delta[3];
  for (int k = 0; k < 3; ++k) {
    const double at = (from[k] + t_in * direction[k] - grid_origin_[k]) / kGridCell;
    cell[k] = std::clamp(static_cast<int>(std::floor(at)), 0, grid_cells_[k] - 1);
    step[k] = direction[k] > 0.0 ? 1 : direction[k] < 0.0 ? -1 : 0;
    next[k] = step[k] == 0 ? HUGE_VAL
                           : (grid_origin_[k] + (cell[k] + (step[k] > 0)) * kGridCell - from[k]) / direction[k];
    delta[k] = step[k] == 0 ? HUGE_VAL : kGridCell / std::fabs(direction[k]);
  }
  std::bitset<kMaxSharedGeoms> tested;
  for (double entry = t_in; entry <= t_out && !(*nearest >= 0.0 && entry > *nearest);) {
    const int index = cell[0] + grid_cells_[0] * (cell[1] + grid_cells_[1] * cell[2]);
    for (int e = cell_start_[index]; e < cell_start_[index + 1]; ++e) {
      const CellEntry& entry_geom = cell_entries_[e];
      if (entry_geom.geom == skip_geom) continue;
      if (entry_geom.shared >= 0) {
        if (tested[entry_geom.shared]) continue;
        tested.set(entry_geom.shared);
      }
      TestGeom(data, from, direction, length_sq, entry_geom.geom, nearest, geom);
    }
    const int k = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
    if (step[k] == 0) return;  // no axis left to cross
    cell[k] += step[k];
    if (cell[k] < 0 || cell[k] >= grid_cells_[k]) return;
    entry = next[k];
    next[k] += delta[k];
  }
}

double RayCaster::NearestHit(const mjData* data, const mjtNum from[3], const mjtNum direction[3],
                             int skip_geom, int* geom) const {
  double nearest = -1.0;
  *geom = -1;
  const double length_sq =
      direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2];
  for (const int g : visible_geoms_) {
    if (g != skip_geom) TestGeom(data, from, direction, length_sq, g, &nearest, geom);
  }
  if (has_grid()) NearestGridHit(data, from, direction, length_sq, skip_geom, &nearest, geom);
  return nearest;
}

double RayCaster::NearestConeHit(const mjtNum from[3], const mjtNum direction[3], double limit) const {
  double nearest = -1.0;
  for (const PipeSection& s : pipe_.sections) {
    if (!s.cone()) continue;
    // Skip a cone the ray leaves behind or does not reach before `limit`.
    const double reach_x =
        limit < 0.0 ? std::copysign(HUGE_VAL, direction[0]) : from[0] + limit * direction[0];
    if (std::fmax(from[0], reach_x) < s.x0 || std::fmin(from[0], reach_x) > s.x1) continue;
    const double z = pipe_.axis_z, thick = pipe_.wall_thickness;
    nearest = Nearer(nearest, ConeSurfaceHit(s.x0, s.x1, s.r0, s.r1, z, from, direction));
    nearest = Nearer(nearest, ConeSurfaceHit(s.x0, s.x1, s.r0 + thick, s.r1 + thick, z, from, direction));
    nearest = Nearer(nearest, RingHit(s.x0, s.r0, s.r0 + thick, z, from, direction));
    nearest = Nearer(nearest, RingHit(s.x1, s.r1, s.r1 + thick, z, from, direction));
  }
  return nearest;
}

const PipeSection* RayCaster::StraightSectionOf(int geom) const {
  for (const PipeSection& s : pipe_.sections) {
    if (!s.cone() && (geom == s.inner_geom || geom == s.outer_geom)) return &s;
  }
  return nullptr;
}

double RayCaster::Cast(const mjData* data, const mjtNum origin[3], const mjtNum direction[3]) const {
  // A hit within this distance of an end plane is on the cap.
  constexpr double kCapTolerance = 1e-6;
  mjtNum from[3] = {origin[0], origin[1], origin[2]};
  double travelled = 0.0;
  for (int opening = 0; opening <= max_openings_; ++opening) {
    // From inside a straight section's inner cylinder its far wall always comes before the outer one.
    int skip_geom = -1;
    for (const PipeSection& s : pipe_.sections) {
      if (!s.cone() && from[0] > s.x0 && from[0] < s.x1 &&
          std::hypot(from[1], from[2] - pipe_.axis_z) < s.r0) {
        skip_geom = s.outer_geom;
      }
    }
    int geom = -1;
    const double t = NearestHit(data, from, direction, skip_geom, &geom);
    const double cone_t = NearestConeHit(from, direction, t);
    if (cone_t >= 0.0 && (t < 0.0 || cone_t < t)) return travelled + cone_t;
    if (t < 0.0) return -1.0;
    const PipeSection* section = StraightSectionOf(geom);
    if (!section) return travelled + t;
    const double hit[3] = {from[0] + t * direction[0], from[1] + t * direction[1],
                           from[2] + t * direction[2]};
    const bool on_cap =
        std::fabs(hit[0] - section->x0) < kCapTolerance || std::fabs(hit[0] - section->x1) < kCapTolerance;
    if (!on_cap || std::hypot(hit[1], hit[2] - pipe_.axis_z) >= section->r0) {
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
